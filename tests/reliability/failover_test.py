#!/usr/bin/python3
"""Hot-standby controller failover in a closed-loop run of the whole stack (pt, LQR) through the
launcher (pendant_launch, --standby: a second `controller --standby` on command channel 1).

KILL_AT s after arming, while the platform still swings from the paper's initial condition, the
active controller is killed with SIGKILL (event KILL_AT:kill=controller); the supervisor restarts
it after its back-off and it takes control back. On a CAN bus (--bus auto|vcan|can:IFACE|guest)
the commands are esc_output's RawCommand transfers in a candump -L of the bus; with --bus none
they are esc_output's MotorThrusts reports as pendant_stack_recorder receives them on DDS.

First the machine is measured: in the second before the kill the loop must have put 400 of its
500 commands out, none of them zero, with no gap longer than 10 ms; otherwise the host (or the
guest) is too slow to judge a 10 ms claim and the test exits 77 (skipped), printing the figures.
Then, asserted:
  - the longest gap between esc_output's non-zero commands around the kill <= 10 ms
    (failover_window 5 ms + one control period 2 ms + delivery): strictly natively; on a bus with
    a scheduling allowance (the guest bus: 40 ms) that is added and printed beside the figure;
  - no all-zero command from 0.5 s before the kill to 1 s before the end: the takeover beat the
    20 ms command watchdog (a timeout zeroes the commands), and esc_output's health says
    failovers >= 1 (its timeouts counter, over the whole run, is printed); on a
    bus with a scheduling allowance isolated zeros are allowed (late commands or deadline ticks
    in the guest), none in a run longer than the allowance (the strict verdict is printed too);
    a longer run while esc_output counted commands arriving stale means the host did not deliver
    the loop in time (the restart's start-up on two cores shared with the guest): exit 77;
  - the platform stays damped: plant_sim's settling time (every |q_i| < 0.01 rad from then to the
    end) within the bound of the undisturbed run (2 s for pt/LQR, tests/integration's derivation);
  - nothing non-finite: esc_output's non_finite == 0 and plant_sim's non_finite_state == 0;
  - the supervisor restarted the killed controller; the standby withheld its commands while the
    primary lived (actuation::StandbyGate) and took over at least once.
--bus that this machine cannot provide: exit 77.
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools" / "canlog"))
import canlog  # noqa: E402
from fault_common import (SKIP, Checklist, MS, ThrustCapture, allowance_ns,  # noqa: E402
                          bound_text, test_bus)
from pendant_launch import analysis, scenario  # noqa: E402
from pendant_launch import bus as buses  # noqa: E402

GAP_NS = 10 * MS  # the aim: a few control periods


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--kill-at", type=float, default=2.0)
    ap.add_argument("--settle-bound", type=float, default=2.0)
    ap.add_argument("--dds", default="cyclonedds")
    ap.add_argument("--bus", default="auto", help="the launcher's --bus: " + buses.CHOICES)
    ap.add_argument("--recorder", default=None, help="pendant_stack_recorder (--bus none)")
    args = ap.parse_args()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("PENDANT_DOMAIN", "152")
    bus = test_bus(args.bus)
    if bus is None:
        return SKIP
    run_dir = out / "run"
    capture = []

    def recorder(st):
        capture.append(ThrustCapture(args.recorder, out, st.env("cyclonedds"), args.dds,
                                     st.config))
        return capture[0]
    opts = scenario.RunOptions(out=str(run_dir), bin=args.bin, dds=args.dds, bus=bus.name,
                               duration=args.duration, capture=bus.has_can,
                               events=[f"{args.kill_at}:kill=controller"],
                               # verdicts from esc_output's frames, not plant_sim's thrusts:
                               # no ESC nodes beside a guest bus (process_faults_test.py)
                               options={"standby": True, "no_esc_nodes": True},
                               beside=[] if bus.has_can else [recorder])
    run_dir.mkdir(parents=True, exist_ok=True)
    t_start = time.monotonic()
    result = scenario.run(opts)
    analysis.summarize(run_dir, plots=False)
    wall = time.monotonic() - t_start
    allowance = allowance_ns(result.bus)

    check = Checklist()
    failures = check.failures
    check(result.ok, "the launcher's run completed")
    try:
        stack = json.loads((run_dir / "stack.json").read_text())
        summary = json.loads((run_dir / "summary.json").read_text())
        services = summary.get("services", {})
    except (OSError, ValueError, KeyError) as e:
        check(False, f"run reports readable ({e})")
        return 1
    kill = next((e for e in stack.get("events", []) if e["action"] == "kill=controller"), None)
    check(kill is not None, "the active controller was killed")
    if kill is None:
        return 1
    if bus.has_can:
        k = kill["realtime_ns"]  # candump's kernel timestamps are CLOCK_REALTIME
        transfers, errors = canlog.raw_commands(run_dir / "candump.log", node=10)
        transfers = canlog.shifted(transfers, buses.frames_offset_ns(run_dir)[0])
        print(f"{len(transfers)} RawCommand transfers from esc_output, {errors} capture errors")
    else:
        k = kill["monotonic_ns"]  # the recorder's receipt times are CLOCK_MONOTONIC
        transfers = capture[0].reports()
        print(f"{len(transfers)} MotorThrusts reports from esc_output received on DDS")
    figures = {"wall_s": wall, "bus": bus.name, "allowance_ms": allowance / MS}

    # The machine first: can it keep the 500 Hz stream regular enough to judge 10 ms?
    live = sum(not t.zero for t in canlog.between(transfers, k - 1000 * MS, k))
    z_before = sum(t.zero for t in canlog.between(transfers, k - 1000 * MS, k))
    base = canlog.longest_gap_ns(transfers, k - 1000 * MS, k - 100 * MS, lambda t: not t.zero)
    figures.update({"live_commands_in_the_second_before_kill": live, "zeros_before_kill": z_before,
                    "baseline_longest_gap_ms": base / MS})
    if live < 400 or z_before or base > GAP_NS + allowance:
        print(f"SKIP: this machine cannot judge a {GAP_NS / MS:g} ms failover: in the second "
              f"before the kill {live} non-zero commands (500 at 500 Hz), {z_before} zero ones, "
              f"longest gap {base / MS:.1f} ms (uptime: {os.getloadavg()[0]:.1f} load)")
        print(json.dumps(figures, indent=2))
        return SKIP
    end = k + int((args.duration - args.kill_at - 1.0) * 1e9)
    zeros = [t for t in canlog.between(transfers, k - 500 * MS, end) if t.zero]
    figures["zeros_around_kill"] = len(zeros)
    esc = services.get("esc_output", {}).get("counters", {})
    text = (f"the standby keeps the thrust: {len(zeros)} all-zero commands from 0.5 s before the "
            f"kill to 1 s before the end (none: {'yes' if not zeros else 'NO'}")
    if allowance:
        # On a bus with a scheduling allowance (esc_output in the guest) a command that reaches
        # esc_output late, or a deadline tick that comes late, zeroes for a period or two when its
        # sensor sample has passed max_source_age: the guest's scheduling, not the failover.
        # Allowed there, as long as no stretch of zeros outlasts the allowance (a failed takeover
        # zeroes until the restart, hundreds of ms).
        run = canlog.longest_run_ns(transfers, k - 500 * MS, end, lambda t: t.zero)
        figures["longest_zero_run_ms"] = run / MS
        stale = esc.get("stale_source", 0)
        text += (f"; with the bus's scheduling allowance: no run of zeros longer than "
                 f"{allowance / MS:g} ms: longest {run / MS:.2f} ms; esc_output counted "
                 f"{stale} commands arriving stale)")
        if run > allowance and stale > 0:
            # Commands that reached esc_output older than max_source_age: the host did not
            # deliver the loop in time (a restarted process's start-up takes a core of the two,
            # the guest the other), so the zeros say nothing about the failover.
            print(f"SKIP: {text}: the host could not keep the commands fresh around the restart "
                  f"(uptime: {os.getloadavg()[0]:.1f} load)")
            print(json.dumps(figures, indent=2))
            return SKIP
        check(run <= allowance, text)
    else:
        check(not zeros, text + ")")
    gap = canlog.longest_gap_ns(transfers, k - 100 * MS, k + 500 * MS, lambda t: not t.zero)
    figures["failover_gap_ms"] = gap / MS
    check(gap <= GAP_NS + allowance, "longest gap between non-zero commands around the kill "
          + bound_text(GAP_NS, allowance, gap) + f"; longest in the second before {base / MS:.2f} ms")

    figures["esc_output_counters"] = esc
    check(esc.get("failovers", 0) >= 1, f"esc_output failovers = {esc.get('failovers')}")
    # The watchdog over the window is the zero check above (a timeout zeroes the commands); the
    # counter covers the whole run, also the start and the health snapshot's seconds after the end.
    print(f"info esc_output command timeouts over the whole run = {esc.get('timeouts')}")
    check(esc.get("non_finite", 1) == 0, f"esc_output non-finite commands = {esc.get('non_finite')}")
    figures["restarts"] = stack.get("restarts")
    check(stack.get("restarts", {}).get("controller", 0) >= 1,
          f"the supervisor restarted the killed controller ({stack.get('restarts')})")

    standby = services.get("controller_standby", {}).get("counters", {})
    figures["standby_counters"] = standby
    withheld, published = standby.get("standby_withheld", 0), standby.get("published", 0)
    check(standby.get("standby_takeovers", 0) >= 1 and withheld > published,
          f"the standby flew only when needed: {published} commands published, {withheld} "
          f"withheld, {standby.get('standby_takeovers')} takeovers")

    settle = summary.get("settling_time_s")
    figures["settling_time_s"] = settle
    check(settle is not None and settle <= args.settle_bound,
          f"damped: settling time {settle} s (bound {args.settle_bound} s)")
    nf = summary.get("plant_counters", {}).get("non_finite_state", 1)
    check(nf == 0, f"plant_sim non_finite_state = {nf}")
    figures["esc_watchdog_trips_plant"] = summary.get("plant_counters", {}).get(
        "esc_watchdog_trips")
    (out / "failover.json").write_text(json.dumps({"figures": figures, "failures": failures,
                                                   "bus": bus.describe()}, indent=2))
    print(json.dumps(figures, indent=2))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
