"""What the reliability tests share besides the CAN log decoder (tools/canlog/canlog.py)."""
import csv
import os
import signal
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(ROOT / "launch"))
MS = 1_000_000
SKIP = 77  # ctest SKIP_RETURN_CODE: this machine cannot judge the claim (the figure is printed)


def allowance_ns(bus=None):
    """The scheduling allowance timing bounds add: the launcher's bus provider's (0 natively), or,
    for a test run inside launch/with-bus, what the harness exports (0 on a native vcan0)."""
    if bus is not None:
        return int(bus.timing_allowance_ms * MS)
    return int(float(os.environ.get("PENDANT_TIMING_ALLOWANCE_MS", "0")) * MS)


def test_bus(name):
    """The bus provider of a reliability test's --bus NAME, or None after printing why the test
    skips: a bus this machine cannot provide, or `auto` giving no CAN bus (the --bus none twin
    covers DDS only)."""
    from pendant_launch import bus as buses
    try:
        bus = buses.resolve(name)
    except ValueError as e:
        print(f"SKIP: {e}")
        return None
    if name == "auto" and not bus.has_can:
        print("SKIP: --bus auto gave no CAN bus here (the --bus none twin covers DDS only)")
        return None
    return bus


def bound_text(strict_ns, allowance, measured_ns):
    """'x ms (within N ms: yes|NO[; bound with allowance M ms])': the strict verdict always."""
    text = (f"{measured_ns / MS:.2f} ms (within {strict_ns / MS:g} ms: "
            f"{'yes' if measured_ns <= strict_ns else 'NO'}")
    if allowance:
        text += f"; bound with the bus's scheduling allowance {(strict_ns + allowance) / MS:g} ms"
    return text + ")"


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
        """env: the run's (ctl.env_for); config: the merged configuration the run reads."""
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
    gave a zero reason (disarmed, watchdog, stale, ...). Times are esc_output's publish times
    (pub_ns: its header.timestamp, CLOCK_MONOTONIC of this host, where the DDS-only runs put
    esc_output), so that the recorder's own scheduling (beside real-time services) does not move
    them; the receipt times where a file has none. Plus offset_ns (CLOCK_REALTIME -
    CLOCK_MONOTONIC to compare with time.time_ns())."""
    sys.path.insert(0, str(ROOT / "idl" / "gen"))
    from pendant_idlgen import wire_enums  # the CSV holds MotorThrusts.zero_reason's wire value
    zero_none = wire_enums()["ZeroReason"]["ZERO_NONE"]
    with open(path, newline="") as f:
        return [ThrustReport(int(r.get("pub_ns") or r["recv_ns"]) + offset_ns,
                             int(r["zero_reason"]) != zero_none)
                for r in csv.DictReader(f)]

