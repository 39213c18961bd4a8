#!/usr/bin/python3
"""Process faults under `deploy/stack up` supervision (Restart=on-failure), asserted from the CAN
frames (run inside deploy/with-vcan), or with --bus dds natively without a bus, from esc_output's
MotorThrusts reports as a DDS listener receives them (pendant_stack_recorder).

The stack (pt, LQR, plant_sim) is started with `stack up`, armed, and then each service is killed in
turn with SIGKILL (controller, estimator, imu_ingest, esc_output), GAP s apart. The supervisor
restarts it after its 0.5 s back-off; as soon as it is restarted the operator arms again (`pendantctl arm`: a fault that lasted longer than latch_after (0.5 s) latched esc_output's
failsafe; a restarted esc_output follows the operator's last, transient-local arm by itself).
candump -L records the bus. Asserted for each kill at time k:
  - zero thrust follows: an all-zero RawCommand within 20 ms (+ the scheduling allowance, README)
    of k, except for esc_output itself, whose death silences the bus (the ESCs' own 50 ms
    timeout is the second line: plant_sim counts it);
  - nothing stale or non-finite meanwhile: no non-zero RawCommand from k + that bound until the
    operator's re-arm (sent as soon as the supervisor restarted the process);
  - the loop resumes: non-zero commands again after the re-arm; the recovery time (kill -> first
    non-zero command, which includes the back-off, the restart, DDS discovery and the re-arm) is
    reported per service;
  - plant_sim applied nothing non-finite (summary.json non_finite_state == 0).
--bus uml-esc: `stack up --esc-in-uml`, esc_output, vcan0 and candump in a user-mode-linux guest, the
rest natively (a kernel without CAN; root, else exit 77 = skipped); esc_output itself is not killed
there (it lives in the guest, out of reach of host signals; --bus dds covers it).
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
from fault_common import (Checklist, MS, ROOT, SLACK_NS, ThrustCapture,  # noqa: E402
                          host_link_env, tap_link_available, vehicle_config)

WATCHDOG_NS = 20 * MS
ORDER = ["controller", "estimator", "imu_ingest", "esc_output"]
ALL = ["esc_output", "controller", "estimator", "imu_ingest", "plant_sim"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--gap", type=float, default=1.0, help="s of running loop before each kill")
    ap.add_argument("--dds", default="cyclonedds")
    ap.add_argument("--bus", default="can", choices=["can", "uml-esc", "dds"],
                    help="can: candump of vcan0 (inside deploy/with-vcan); uml-esc: esc_output and "
                         "vcan0 in a user-mode-linux guest, the rest natively (root); dds: "
                         "natively, no bus, esc_output's MotorThrusts reports (needs --recorder)")
    ap.add_argument("--recorder", default=None, help="pendant_stack_recorder (--bus dds)")
    args = ap.parse_args()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    run_dir = out / "rundir"
    plant_out = out / "plant"
    env = dict(os.environ)
    env.setdefault("PENDANT_DOMAIN", "155")
    env.setdefault("PENDANT_FASTDDS_TRANSPORT", "udp")
    stack = [sys.executable, str(ROOT / "deploy" / "stack")]
    order = ORDER
    bus_args = ["--can", "none" if args.bus == "dds" else "vcan0"]
    if args.bus == "uml-esc":
        if not tap_link_available():
            return 77  # ctest SKIP_RETURN_CODE
        env.update(host_link_env(env))  # pendantctl and the arming helper reach the guest
        order = [n for n in ORDER if n != "esc_output"]
        bus_args += ["--esc-in-uml", "auto", "--candump", str(out / "candump.log")]
    pctl = [str(Path(args.bin) / "pendantctl")]

    def ctl(*words, timeout=60):
        return subprocess.run(pctl + list(words), env=env, capture_output=True, text=True,
                              timeout=timeout)

    def status():
        try:
            return json.loads((run_dir / "status.json").read_text())["processes"]
        except (OSError, ValueError, KeyError):
            return {}

    check = Checklist()
    failures = check.failures

    dump_path = out / "candump.log"
    config = vehicle_config(out)
    if args.bus == "can":
        capture = canlog.Capture(dump_path)
    elif args.bus == "uml-esc":
        capture = None  # candump runs beside esc_output in the guest (deploy/stack --candump)
    else:
        capture = ThrustCapture(args.recorder, out, env, args.dds, config)
    t0 = time.monotonic()
    up = subprocess.run(stack + ["up", "--run-dir", str(run_dir), "--bin", args.bin, "--dds",
                                 args.dds, "--plant-out", str(plant_out), "--config", str(config)]
                        + bus_args,
                        env=env, timeout=60)
    kills = []
    armer = None
    try:
        check(up.returncode == 0, f"stack up (status {up.returncode})")
        r = ctl("wait", "--ready", ",".join(ALL), "--timeout", "60", timeout=90)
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
            check(True, f"{name}: restarted by the supervisor "
                  f"({(rec['restarted_ns'] - rec['kill_ns']) / 1e9:.2f} s) and re-armed")
            kills.append(rec)
        time.sleep(args.gap)
    finally:
        if armer is not None:
            armer.stdin.close()
            armer.wait(timeout=10)
        subprocess.run(stack + ["down", "--run-dir", str(run_dir)], env=env, timeout=60)
        time.sleep(0.3)
        if capture is not None:
            capture.stop()
    wall = time.monotonic() - t0

    if args.bus != "dds":
        transfers, errors = canlog.raw_commands(dump_path, node=10)
        # In a guest of its own the frames carry the guest's clock: moved onto the host's.
        transfers = canlog.shifted(transfers, -canlog.guest_clock_offset_ns(run_dir))
        print(f"{len(transfers)} RawCommand transfers from esc_output, {errors} capture errors")
    else:  # the kill times are CLOCK_REALTIME (time.time_ns()), the recorder's CLOCK_MONOTONIC
        offset = time.time_ns() - time.monotonic_ns()
        transfers = capture.reports(offset)
        print(f"{len(transfers)} MotorThrusts reports from esc_output received on DDS")
    results = []
    for i, rec in enumerate(kills):
        name, k = rec["name"], rec["kill_ns"]
        nxt = kills[i + 1]["kill_ns"] if i + 1 < len(kills) else 1 << 62
        res = {"service": name}
        if name != "esc_output":
            z = canlog.first(transfers, k, lambda t: t.zero)
            dz = (z.t_ns - k) if z else None
            res["zero_after_kill_ms"] = dz / MS if dz is not None else None
            check(dz is not None and dz <= WATCHDOG_NS + SLACK_NS,
                  f"{name}: zero thrust {dz / MS if dz is not None else float('nan'):.1f} ms after "
                  f"the kill (within 20 ms: {'yes' if dz is not None and dz <= WATCHDOG_NS else 'NO'};"
                  f" bound with allowance {(WATCHDOG_NS + SLACK_NS) / MS:.0f} ms)")
        # Until the operator's arm nothing may move the rotors. A restarted esc_output arms itself
        # from the operator's last (transient-local) arm: its window ends at the restart.
        until = rec["restarted_ns"] if name == "esc_output" else rec["arm_ns"]
        stale = [t for t in canlog.between(transfers, k + WATCHDOG_NS + SLACK_NS, until)
                 if not t.zero]
        check(not stale, f"{name}: no non-zero command while it was down "
              f"({(until - k) / 1e9:.2f} s): {len(stale)} found")
        back = canlog.first(transfers, k + WATCHDOG_NS + SLACK_NS, lambda t: not t.zero)
        ok = back is not None and back.t_ns < nxt
        res["recovery_s"] = (back.t_ns - k) / 1e9 if ok else None
        res["restart_s"] = (rec["restarted_ns"] - k) / 1e9
        check(ok, f"{name}: the loop resumed" +
              (f" {(back.t_ns - k) / 1e9:.2f} s after the kill" if ok else ""))
        results.append(res)

    try:
        summary = json.loads((plant_out / "summary.json").read_text())
        nf = summary.get("plant_counters", {}).get("non_finite_state", 1)
        trips = summary.get("plant_counters", {}).get("esc_watchdog_trips")
    except (OSError, ValueError):
        nf, trips = None, None
    check(nf == 0, f"plant_sim applied nothing non-finite (non_finite_state = {nf}); "
          f"ESC watchdog trips {trips}")
    report = {"wall_s": wall, "kills": results, "esc_watchdog_trips": trips,
              "can_mode": os.environ.get("PENDANT_CAN_MODE", "none (DDS only)"), "bus": args.bus,
              "failures": failures}
    (out / "process_faults.json").write_text(json.dumps(report, indent=2))
    print(json.dumps(report, indent=2))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
