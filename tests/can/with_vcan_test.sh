#!/bin/bash
# launch/with-bus passes the command's exit status and output through and exports the mode.
set -u
harness="$1"
mode="$("${harness}" --mode)" || { echo "FAIL: --mode"; exit 1; }
[[ "${mode}" == native-vcan || "${mode}" == uml-vcan ]] || { echo "FAIL: mode '${mode}'"; exit 1; }
out="$("${harness}" -- bash -c 'echo "mode=$PENDANT_CAN_MODE cwd=$PWD"; ip link show vcan0 >/dev/null && echo vcan-ok; exit 7' 2>/dev/null)"
rc=$?
[[ ${rc} == 7 ]] || { echo "FAIL: exit status ${rc}, expected 7"; exit 1; }
grep -qx "mode=${mode} cwd=${PWD}" <<<"${out}" || { echo "FAIL: output '${out}'"; exit 1; }
grep -qx vcan-ok <<<"${out}" || { echo "FAIL: no vcan0: '${out}'"; exit 1; }
# The overall timeout kills the command (and UML) and reports 124.
"${harness}" --timeout 2 -- sleep 30 >/dev/null 2>&1
rc=$?
[[ ${rc} == 124 ]] || { echo "FAIL: timeout gave ${rc}, expected 124"; exit 1; }
# A missing UML kernel is a clear error (only meaningful where UML would be used).
if [[ "${mode}" == uml-vcan ]]; then
  err="$(PENDANT_UML_KERNEL=/nonexistent/linux.uml "${harness}" -- true 2>&1)"
  rc=$?
  [[ ${rc} == 125 && "${err}" == *"/nonexistent/linux.uml not found"* ]] || { echo "FAIL: missing UML: ${rc} ${err}"; exit 1; }
fi
echo "with-vcan harness OK (${mode})"
