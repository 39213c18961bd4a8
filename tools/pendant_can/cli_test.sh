#!/bin/bash
# pendant-can against the issue's published frame and round trips through decode.
set -u
cli="$1"
fail() { echo "FAIL: $*"; exit 1; }
out="$("${cli}" encode rawcommand --node 10 --priority 16 --transfer-id 0 0,1000,8191,-8192)" || fail "encode exit"
[[ "${out}" == "1004060A#0003A03FF7C020C0" ]] || fail "spec example: got '${out}'"

out="$("${cli}" encode rawcommand --node 10 --priority 16 --transfer-id 5 1,2,3,4,5,6,7,8)"
[[ $(wc -l <<<"${out}") == 3 ]] || fail "8 ESCs should be 3 frames: ${out}"
dec="$("${cli}" decode <<<"${out}" 2>/dev/null)"
[[ "${dec}" == "node 10 prio 16 tid 5 frames 3 uavcan.equipment.esc.RawCommand cmd=[1,2,3,4,5,6,7,8]" ]] || fail "decode: '${dec}'"

# candump -L lines, a Status transfer, and malformed input reported with a reason.
st="$("${cli}" encode status --node 42 --priority 24 --transfer-id 1 --error-count 3 --voltage 16 \
      --current 2.5 --temperature 300 --rpm 5000 --power-rating-pct 40 --esc-index 2)"
[[ $(wc -l <<<"${st}") == 3 ]] || fail "Status should be 3 frames"
dump="$(sed 's/^/(1700000000.000100) vcan0 /' <<<"${st}")"
dec="$("${cli}" decode <<<"${dump}" 2>/dev/null)"
[[ "${dec}" == *"uavcan.equipment.esc.Status error_count=3 voltage=16 current=2.5 temperature=300 rpm=5000 power_rating_pct=40 esc_index=2"* ]] || fail "status decode: '${dec}'"
bad="$(sed -n 2p <<<"${st}")"
dec="$("${cli}" decode <<<"${bad}
1004060A#0003A03FF7C020E0
12345678#C0
garbage
123#00" 2>/dev/null)"
grep -q "line 1: malformed: missing start" <<<"${dec}" || fail "missing start: ${dec}"
grep -q "line 2: malformed: bad toggle" <<<"${dec}" || fail "bad toggle: ${dec}"
grep -q "line 3: malformed: unknown type" <<<"${dec}" || fail "unknown type: ${dec}"
grep -q "line 4: unparsed" <<<"${dec}" || fail "unparsed: ${dec}"
grep -q "line 5: ignored: standard-id" <<<"${dec}" || fail "standard id: ${dec}"
"${cli}" encode rawcommand 9000 >/dev/null 2>&1 && fail "9000 is not an int14"
echo "pendant-can OK"
