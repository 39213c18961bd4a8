"""What the reliability tests share besides the CAN log decoder (tools/canlog/canlog.py)."""
import csv
import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent
MS = 1_000_000
# The scheduling allowance the CAN-timed bounds add: the guest is one emulated CPU on a shared host,
# where processes are sometimes not run for tens of ms. Measured figures are always printed against
# the strict bounds as well.
SLACK_NS = int(float(os.environ.get("PENDANT_RELIABILITY_SLACK_MS", "40")) * MS)


def tap_link_available():
    """--bus uml-esc links the guest over a TAP device: root and /dev/net/tun. Prints the skip
    reason when they are missing (the caller then exits 77, ctest's SKIP_RETURN_CODE)."""
    if os.geteuid() == 0 and Path("/dev/net/tun").exists():
        return True
    print("SKIP: --bus uml-esc needs root and /dev/net/tun for the guest's TAP link")
    return False


def host_link_env(env):
    """The DDS settings of the host side of PENDANT_DOMAIN's TAP link (deploy/stack link-env), so
    pendantctl and test helpers reach esc_output in the guest as the services do."""
    r = subprocess.run([sys.executable, str(ROOT / "deploy" / "stack"), "link-env", "auto", "host"],
                       env=env, check=True, capture_output=True, text=True)
    return json.loads(r.stdout)["env"]


def vehicle_config(out):
    """The stack's config with the vehicle setting esc_output.latch_after_ms: 500 (a watchdog or
    staleness fault lasting longer latches failsafe until an explicit arm; 0 in the shipped config,
    deploy/config/pendant.yaml says why). Written to OUT/vehicle.yaml; returns its path."""
    text = (ROOT / "deploy" / "config" / "pendant.yaml").read_text()
    text, n = re.subn(r"^(  latch_after_ms:) .*$", r"\1 500", text, count=1, flags=re.M)
    assert n == 1, "esc_output.latch_after_ms not found in deploy/config/pendant.yaml"
    p = Path(out) / "vehicle.yaml"
    p.write_text(text)
    return p


class Checklist:
    """Named pass/fail checks: `check(ok, what)` prints "ok   what" or "FAIL what" and remembers the
    failures; `failures` is the list of what failed (empty when all passed)."""

    def __init__(self):
        self.failures = []

    def __call__(self, ok, what):
        print(("ok   " if ok else "FAIL ") + what, flush=True)
        if not ok:
            self.failures.append(what)
        return bool(ok)


class ThrustReport:
    """One MotorThrusts report of esc_output as the recorder received it: the DDS-only stand-in for
    a RawCommand transfer (the same fields canlog's helpers use)."""
    __slots__ = ("t_ns", "zero")

    def __init__(self, t_ns, zero):
        self.t_ns, self.zero = t_ns, zero


class ThrustCapture:
    """The DDS-only stand-in for canlog.Capture: pendant_stack_recorder records esc_output's
    MotorThrusts reports into OUT/recorder/thrusts.csv (log in OUT/recorder.log) until stop()."""

    def __init__(self, recorder, out, env, dds, config, platform="pt"):
        self.csv_path = Path(out) / "recorder" / "thrusts.csv"
        renv = dict(env, PENDANT_DDS="cyclonedds" if dds == "mixed" else dds)
        self.proc = subprocess.Popen([recorder, "--out", str(Path(out) / "recorder"), "--config",
                                      str(config), "--platform", platform, "--topics", "thrusts"],
                                     env=renv, stdout=open(Path(out) / "recorder.log", "wb"),
                                     stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        self.proc.wait(timeout=30)

    def reports(self, offset_ns=0):
        return thrust_reports(self.csv_path, offset_ns)


def thrust_reports(path, offset_ns=0):
    """thrusts.csv (pendant_stack_recorder) -> [ThrustReport] in receipt order; zero when esc_output
    gave a zero reason (disarmed, watchdog, stale, ...). Times are the recorder's CLOCK_MONOTONIC
    receipt times + offset_ns (CLOCK_REALTIME - CLOCK_MONOTONIC to compare with time.time_ns())."""
    sys.path.insert(0, str(ROOT / "idl" / "gen"))
    from pendant_idlgen import wire_enums  # the CSV holds MotorThrusts.zero_reason's wire value
    zero_none = wire_enums()["ZeroReason"]["ZERO_NONE"]
    with open(path, newline="") as f:
        return [ThrustReport(int(r["recv_ns"]) + offset_ns, int(r["zero_reason"]) != zero_none)
                for r in csv.DictReader(f)]

