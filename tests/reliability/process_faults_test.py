#!/usr/bin/python3
"""Process faults under the launcher's supervisor (`pendant up`: Restart=on-failure, as systemd),
on the vehicle configuration (--vehicle: failsafe latches after 500 ms).

The stack (pt, LQR, plant_sim) is started with `up`, armed, and then each service is killed in turn
with SIGKILL (controller, estimator, imu_ingest, esc_output), GAP s apart. The supervisor restarts
it after its 0.5 s back-off; as soon as status.json shows it restarted the operator arms again (a
fault longer than latch_after latched esc_output's failsafe; a restarted esc_output follows the
operator's last, transient-local arm by itself). On a CAN bus the commands are esc_output's
RawCommand transfers in a candump -L of the bus; with --bus none its MotorThrusts reports as
pendant_stack_recorder receives them on DDS. Asserted for each kill at time k:
  - the supervisor restarted the process (status.json: one more restart, running);
  - zero thrust follows: an all-zero command within 20 ms of k (strictly natively; on a bus with a
    scheduling allowance, the guest bus's 40 ms, that is added and printed beside the figure),
    except for esc_output itself, whose death silences the bus (the ESCs' own 50 ms timeout is the
    second line: plant_sim counts it);
  - nothing stale or non-finite meanwhile: no non-zero command from k + that bound until the
    operator's re-arm;
  - the loop resumes: non-zero commands again after the re-arm (recovery time reported);
  - plant_sim applied nothing non-finite (non_finite_state == 0).
First the machine is measured: fewer than 250 non-zero commands in the second before the first
kill (500 at 500 Hz) is a host too slow to judge, exit 77 with the figure.
Where the bus side is not on this host (the guest bus) esc_output is out of reach of its signals
and not killed (--bus none covers it). A --bus this machine cannot provide: exit 77.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools" / "canlog"))
import canlog  # noqa: E402
from fault_common import (SKIP, Checklist, MS, ThrustCapture, allowance_ns,  # noqa: E402
                          bound_text, test_bus)
from pendant_launch import bus as buses, cli, config, ctl  # noqa: E402

WATCHDOG_NS = 20 * MS
ORDER = ["controller", "estimator", "imu_ingest", "esc_output"]
ALL = ["esc_output", "controller", "estimator", "imu_ingest", "plant_sim"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--gap", type=float, default=1.0, help="s of running loop before each kill")
    ap.add_argument("--dds", default="cyclonedds")
    ap.add_argument("--bus", default="auto", help="the launcher's --bus: " + buses.CHOICES)
    ap.add_argument("--recorder", default=None, help="pendant_stack_recorder (--bus none)")
    args = ap.parse_args()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    run_dir = out / "rundir"
    plant_out = out / "plant"
    os.environ.setdefault("PENDANT_DOMAIN", "155")
    bus = test_bus(args.bus)
    if bus is None:
        return SKIP
    allowance = allowance_ns(bus)
    order = ORDER if bus.bus_side_here else [n for n in ORDER if n != "esc_output"]
    # --no-esc-nodes: every verdict is read from esc_output's RawCommand frames (or its thrust
    # reports), not from what plant_sim applies; the simulated ESC nodes beside a guest bus would
    # only add to the guest's one CPU (the stack tests close the loop through them).
    up_args = ["--no-record", "--run-dir", str(run_dir), "--bin", args.bin, "--dds", args.dds, "--bus", bus.name,
               "--plant-out", str(plant_out), "--vehicle", "--no-esc-nodes"] + (["--capture"] if bus.has_can else [])
    env = ctl.env_for(bus, "cyclonedds" if args.dds == "mixed" else args.dds)
    pctl = [str(Path(args.bin) / "pendantctl")]

    def ctl_run(*words, timeout=60):
        return subprocess.run(pctl + list(words), env=env, capture_output=True, text=True,
                              timeout=timeout)

    def status():
        try:
            return json.loads((run_dir / "status.json").read_text())["processes"]
        except (OSError, ValueError, KeyError):
            return {}

    check = Checklist()
    failures = check.failures

    dump_path = run_dir / "candump.log"
    capture = None if bus.has_can else ThrustCapture(args.recorder, out, env, args.dds,
                                                     config.VEHICLE)
    t0 = time.monotonic()
    up = cli.main(["up"] + up_args)
    kills = []
    armer = None
    try:
        check(up == 0, f"pendant up (status {up})")
        r = ctl_run("wait", "--ready", ",".join(ALL), "--timeout", "60", timeout=90)
        check(r.returncode == 0, f"every process active ({r.stderr.strip()})")
        # One long-lived operator for every arm (pendantctl would rediscover DDS each time).
        armer = subprocess.Popen([str(Path(args.bin) / "pendant_fault_injector"), "--arm-server"],
                                 env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

        def arm():
            armer.stdin.write("arm\n")
            armer.stdin.flush()
            reply = armer.stdout.readline().split()
            return int(reply[1]) if reply and reply[0] == "done" else None

        check(arm() is not None, "armed")
        for name in order:
            time.sleep(args.gap)
            before = status().get(name, {})
            pid, restarts = before.get("pid"), before.get("restarts", 0)
            if not pid:
                check(False, f"{name}: pid from status.json")
                continue
            rec = {"name": name, "pid": pid, "kill_ns": time.time_ns()}
            os.kill(pid, signal.SIGKILL)  # a process of this test's own stack, by its id
            deadline = time.monotonic() + 30
            s = {}
            while time.monotonic() < deadline:
                s = status().get(name, {})
                if s.get("restarts", 0) > restarts and s.get("running"):
                    break
                time.sleep(0.05)
            # When the supervisor started the new process (status.json is written every 100 ms and
            # read here every 50 ms, so noticing the restart comes later: a restarted esc_output
            # can already be answering then).
            rec["restarted_ns"] = s.get("started_ns") or time.time_ns()
            # Re-arm as soon as the supervisor has restarted it: esc_output (re-)armed waits for
            # a fresh command, so the arm can go before the restarted process is ready.
            rec["arm_ns"] = arm() or time.time_ns()
            check(s.get("restarts", 0) > restarts and s.get("running"),
                  f"{name}: restarted by the supervisor "
                  f"({(rec['restarted_ns'] - rec['kill_ns']) / 1e9:.2f} s after the kill; "
                  f"restarts {restarts} -> {s.get('restarts')}) and re-armed")
            kills.append(rec)
        time.sleep(args.gap)
    finally:
        if armer is not None:
            armer.stdin.close()
            armer.wait(timeout=10)
        cli.main(["down", "--run-dir", str(run_dir)])
        time.sleep(0.3)
        if capture is not None:
            capture.stop()
    wall = time.monotonic() - t0

    if bus.has_can:
        transfers, errors = canlog.raw_commands(dump_path, node=10)
        # A bus side on another clock: its frames moved onto this host's.
        transfers = canlog.shifted(transfers, buses.frames_offset_ns(run_dir)[0])
        print(f"{len(transfers)} RawCommand transfers from esc_output, {errors} capture errors")
    else:  # the kill times are CLOCK_REALTIME (time.time_ns()), the recorder's CLOCK_MONOTONIC
        offset = time.time_ns() - time.monotonic_ns()
        transfers = capture.reports(offset)
        print(f"{len(transfers)} MotorThrusts reports from esc_output received on DDS")
    # The machine first: the loop must have put at least half of its 500 commands a second out in
    # the second before the first kill, or this host (or guest) is too slow to judge (exit 77).
    if kills:
        k0 = kills[0]["kill_ns"]
        live = sum(not t.zero for t in canlog.between(transfers, k0 - 1000 * MS, k0))
        if live < 250:
            print(f"SKIP: {live} non-zero commands in the second before the first kill (500 at "
                  f"500 Hz): too slow to judge (load {os.getloadavg()[0]:.1f})")
            return SKIP
    results = []
    for i, rec in enumerate(kills):
        name, k = rec["name"], rec["kill_ns"]
        nxt = kills[i + 1]["kill_ns"] if i + 1 < len(kills) else 1 << 62
        res = {"service": name}
        if name != "esc_output":
            z = canlog.first(transfers, k, lambda t: t.zero)
            dz = (z.t_ns - k) if z else None
            res["zero_after_kill_ms"] = dz / MS if dz is not None else None
            check(dz is not None and dz <= WATCHDOG_NS + allowance,
                  f"{name}: zero thrust after the kill "
                  + (bound_text(WATCHDOG_NS, allowance, dz) if dz is not None else "never"))
        # Until the operator's arm nothing may move the rotors. A restarted esc_output arms itself
        # from the operator's last (transient-local) arm: its window ends at the restart.
        until = rec["restarted_ns"] if name == "esc_output" else rec["arm_ns"]
        stale = [t for t in canlog.between(transfers, k + WATCHDOG_NS + allowance, until)
                 if not t.zero]
        check(not stale, f"{name}: no non-zero command while it was down "
              f"({(until - k) / 1e9:.2f} s): {len(stale)} found")
        back = canlog.first(transfers, k + WATCHDOG_NS + allowance, lambda t: not t.zero)
        ok = back is not None and back.t_ns < nxt
        res["recovery_s"] = (back.t_ns - k) / 1e9 if ok else None
        res["restart_s"] = (rec["restarted_ns"] - k) / 1e9
        check(ok, f"{name}: the loop resumed" +
              (f" {(back.t_ns - k) / 1e9:.2f} s after the kill" if ok else ""))
        results.append(res)

    try:
        summary = json.loads((plant_out / "plant.json").read_text())  # plant_sim's own figures
        nf = summary.get("plant_counters", {}).get("non_finite_state", 1)
        trips = summary.get("plant_counters", {}).get("esc_watchdog_trips")
    except (OSError, ValueError):
        nf, trips = None, None
    check(nf == 0, f"plant_sim applied nothing non-finite (non_finite_state = {nf}); "
          f"ESC watchdog trips {trips}")
    report = {"wall_s": wall, "kills": results, "esc_watchdog_trips": trips,
              "bus": bus.describe(), "allowance_ms": allowance / MS,
              "failures": failures}
    (out / "process_faults.json").write_text(json.dumps(report, indent=2))
    print(json.dumps(report, indent=2))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
