#!/usr/bin/python3
"""The vehicle's real-time profile reaches every thread: `pendant up --realtime --bus none
--no-plant` on each vendor, then, for each service of the sample path (esc_output, controller,
estimator, imu_ingest), every thread in /proc/PID/task (the loop's and the DDS vendor's receive,
delivery and event threads) runs SCHED_FIFO at the priority of services.<name>.realtime in
deploy/config/pendant.yaml, and the process's memory is locked (VmLck > 0 in /proc/PID/status) where
the profile says lock_memory. One thread is left out by name: "stop-signal" (dds::StopOnSignal),
created before the profile is applied, off the sample path: it only waits for SIGTERM. Exit 77
(skipped) where this process may not use SCHED_FIFO (no CAP_SYS_NICE): there the services fall
back to the default scheduler by design.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "launch"))
from pendant_launch import config  # noqa: E402

SKIP = 77
SAMPLE_PATH = ["esc_output", "controller", "estimator", "imu_ingest"]
SCHED_FIFO = 1  # linux/sched.h
OFF_SAMPLE_PATH = {"stop-signal"}  # thread names


def may_use_fifo():
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))
    except PermissionError:
        return False
    os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    return True


def threads(pid):
    """[(tid, name, policy, rt_priority)] from /proc/PID/task/*/stat (proc(5): fields 40, 41)."""
    out = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            stat = (task / "stat").read_text()
        except OSError:
            continue  # the thread ended meanwhile
        name = stat[stat.index("(") + 1:stat.rindex(")")]
        fields = stat[stat.rindex(")") + 2:].split()  # fields[0] is field 3 (state)
        out.append((int(task.name), name, int(fields[38]), int(fields[37])))
    return out


def locked_kb(pid):
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmLck:"):
            return int(line.split()[1])
    return 0


def wait_active(run_dir, log_dir, names, timeout_s=30.0):
    """The pids once every service's log says it is active (its threads then exist)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            status = json.loads((run_dir / "status.json").read_text())
        except (OSError, ValueError):
            status = None
        if status:
            logs = {n: (log_dir / f"{n}.log") for n in names}
            if all(p.exists() and ": active on " in p.read_text() for p in logs.values()):
                return {n: status["processes"][n]["pid"] for n in names}
        time.sleep(0.2)
    return None


def check_vendor(args, vendor, profile):
    run_dir = Path(args.out).resolve() / vendor
    log_dir = run_dir / "logs"
    shutil.rmtree(run_dir, ignore_errors=True)  # a previous run's logs say "active" already
    run_dir.mkdir(parents=True)
    launcher = [sys.executable, "-m", "pendant_launch"]
    env = dict(os.environ, PYTHONPATH=str(ROOT / "launch"))
    up = subprocess.run(launcher + ["up", "--bus", "none", "--realtime", "--no-record",
                                    "--no-plant", "--dds", vendor, "--bin", args.bin,
                                    "--run-dir", str(run_dir), "--log-dir", str(log_dir)],
                        cwd=ROOT, env=env, capture_output=True, text=True)
    failures = []
    try:
        if up.returncode != 0:
            return [f"{vendor}: pendant up failed ({up.returncode}): {up.stdout}{up.stderr}"]
        pids = wait_active(run_dir, log_dir, SAMPLE_PATH)
        if pids is None:
            return [f"{vendor}: the services did not all report active within 30 s"]
        for name in SAMPLE_PATH:
            want = profile[name]["realtime"]
            ts = [t for t in threads(pids[name]) if t[1] not in OFF_SAMPLE_PATH]
            wrong = [t for t in ts if t[2] != SCHED_FIFO or t[3] != want["fifo_priority"]]
            kb = locked_kb(pids[name])
            print(f"{'ok  ' if not wrong else 'FAIL'} {vendor} {name}: {len(ts) - len(wrong)} of "
                  f"{len(ts)} threads SCHED_FIFO {want['fifo_priority']}"
                  + "".join(f"; {n} (tid {tid}) policy {p} priority {r}" for tid, n, p, r in wrong))
            if wrong or not ts:
                failures.append(f"{vendor} {name}: threads not at SCHED_FIFO "
                                f"{want['fifo_priority']}")
            if want.get("lock_memory"):
                print(f"{'ok  ' if kb > 0 else 'FAIL'} {vendor} {name}: memory locked "
                      f"(VmLck {kb} kB)")
                if kb <= 0:
                    failures.append(f"{vendor} {name}: memory not locked")
    finally:
        subprocess.run(launcher + ["down", "--run-dir", str(run_dir)], cwd=ROOT, env=env,
                       capture_output=True)
    return failures


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--dds", nargs="+", default=["cyclonedds", "fastdds"])
    args = ap.parse_args()
    if not may_use_fifo():
        print("SKIP: this process may not use SCHED_FIFO (no CAP_SYS_NICE): the services run on "
              "the default scheduler there, with a warning")
        return SKIP
    profile = yaml.safe_load(config.VEHICLE.read_text())["services"]
    failures = []
    for vendor in args.dds:
        failures += check_vendor(args, vendor, profile)
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
