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

# DSDL saturated cast (issue 21): voltage 65536 is 65504 on the wire (0x7BFF, bytes FF 7B after the
# CRC and the 4-byte error_count), -1e6 A is -65504 (0xFBFF).
st="$("${cli}" encode status --node 20 --priority 16 --transfer-id 0 --voltage 65536 --current -1e6)"
f1="$(sed -n 1p <<<"${st}")"; f2="$(sed -n 2p <<<"${st}")"
[[ "${f1:21:2}" == "FF" && "${f2:9:6}" == "7BFFFB" ]] || fail "saturated float16: ${st}"
dec="$("${cli}" decode <<<"${st}" 2>/dev/null)"
[[ "${dec}" == *"voltage=65504 current=-65504 "* ]] || fail "saturated decode: '${dec}'"

# Incomplete transfers (issue 21), each on its own line with the reason.
raw="$("${cli}" encode rawcommand --node 10 --priority 16 --transfer-id 5 1,2,3,4,5,6,7,8)"
next="$("${cli}" encode rawcommand --node 10 --priority 16 --transfer-id 6 9,9,9,9,9,9,9,9)"
two="$(sed -n 1,2p <<<"${raw}")"
# The last frame never arrives: reported at the end of the input.
dec="$("${cli}" decode <<<"${two}" 2>/dev/null)"
[[ "${dec}" == "line 1: malformed: incomplete transfer: node 10 tid 5 uavcan.equipment.esc.RawCommand, 2 frames, no end of transfer before the end of the input" ]] \
  || fail "incomplete: '${dec}'"
# Interrupted by the node's next transfer, which still decodes.
dec="$("${cli}" decode <<<"${two}
${next}" 2>/dev/null)"
grep -qx "line 1: malformed: interrupted transfer: node 10 tid 5 uavcan.equipment.esc.RawCommand, 2 frames, a new transfer started at line 3" <<<"${dec}" \
  || fail "interrupted: '${dec}'"
grep -q "tid 6 frames 3 uavcan.equipment.esc.RawCommand cmd=\[9,9,9,9,9,9,9,9\]" <<<"${dec}" \
  || fail "transfer after the interrupted one: '${dec}'"
# Timed out: candump -L times; another node's frame 3 s later (the timeout is 2 s).
ns="$("${cli}" encode nodestatus --node 20 --uptime 1)"
dump="(100.000000) vcan0 $(sed -n 1p <<<"${raw}")
(100.000200) vcan0 $(sed -n 2p <<<"${raw}")
(103.000000) vcan0 ${ns}"
dec="$("${cli}" decode <<<"${dump}" 2>/dev/null)"
grep -qx "line 1: malformed: timed out transfer: node 10 tid 5 uavcan.equipment.esc.RawCommand, 2 frames, no end of transfer within the transfer timeout (line 3)" <<<"${dec}" \
  || fail "timed out: '${dec}'"
grep -q "uavcan.protocol.NodeStatus uptime_sec=1" <<<"${dec}" || fail "frame after the timeout: '${dec}'"
summary="$("${cli}" decode <<<"${dump}" 2>&1 >/dev/null)"
[[ "${summary}" == *"malformed 1 "*"timed out 1, interrupted 0, incomplete 0)"* ]] || fail "summary: '${summary}'"
echo "pendant-can OK"
