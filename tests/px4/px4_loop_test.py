#!/usr/bin/env python3
"""Closed loop with a simulated PX4 on uXRCE-DDS (issue 18, tests).

One timed run of the launcher (pendant_launch.scenario.run with `--fc px4`, no bus): plant_sim
--fc px4 publishes PX4's topics (vehicle_attitude, vehicle_angular_velocity, vehicle_odometry: px4_msgs types, rt/fmu/out/..., the
agent's QoS) on --fc-dds, imu_ingest --fc px4 reads them, esc_output --output px4 answers with
OffboardControlMode heartbeats and ActuatorMotors, and plant_sim applies those to the model.

Checks (each printed with its figure):
  * the run completed, plant_sim ran from the arm to the end, no restarts, nothing non-finite;
  * damped: settling time (every |q_i| < 0.01 rad from then on) <= 1.5 x the offline figure that
    `pendant-offline --estimator ekf` gives for the same platform, law and initial condition now
    (its own defaults: the paper's model and gains, as the stack's config);
  * PX4 traffic: the heartbeat reached plant_sim at >= 2 Hz over the run, offboard was never lost,
    ActuatorMotors were applied;
  * PX4's clock (--px4-clock-offset-s, --px4-clock-drift-ppm, --px4-clock-steps: the launcher's
    run options for plant_sim): imu_ingest counted exactly
    --expect-jumps clock jumps (an offset and a drift are absorbed by the estimator, each step is
    one jump), and with steps it refused the samples mapped across them (counted) and still damped.
The host first: more than 20 plant_sim ticks over 50 ms late, or over 5 % of esc_output's commands
zeroed as stale or timed out, is a host that did not keep real time: skipped (77) with the figures.
Exit 0 pass, 1 fail, 77 skipped.
"""
import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "launch"))
from pendant_launch import analysis, scenario  # noqa: E402

SKIP = 77  # ctest SKIP_RETURN_CODE
# The simulated PX4 (plant_sim) first, as on a vehicle where the agent runs before the companion's
# stack. Started last, its Fast DDS participant finds Cyclone participants that started before it
# only at their next SPDP announcement (about 8 s later on a loopback without multicast):
# tests/px4/README.md, "Mixed vendors".
# 1 s between starts: plant_sim's Fast DDS participant must be up before the first Cyclone one
# probes for it (it was not, in one run of three, with no delay).
PX4_FIRST = "plant_sim,esc_output,controller,estimator,imu_ingest"


def log(msg):
    print(f"[px4_loop] {msg}", flush=True)


class Checks:
    def __init__(self):
        self.failed = []

    def check(self, name, ok, detail):
        log(f"{'PASS' if ok else 'FAIL'} {name}: {detail}")
        if not ok:
            self.failed.append(name)


def offline_settling(args, out):
    d = out / "offline"
    argv = [str(Path(args.bin) / "pendant-offline"), "--platform", args.platform, "--controller",
            args.controller, "--estimator", "ekf", "--duration", str(args.duration), "--out", str(d)]
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
    return json.loads((d / "summary.json").read_text()).get("settling_time_s")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", required=True)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--platform", default="pt")
    ap.add_argument("--controller", default="lqr")
    ap.add_argument("--dds", default="cyclonedds", help="the stack's vendor (cyclonedds|fastdds)")
    ap.add_argument("--fc-dds", default="fastdds", help="the simulated PX4's side")
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--factor", type=float, default=1.5, help="bound = factor x offline settling")
    ap.add_argument("--px4-clock-offset-s", default=None, help="the launcher's run option")
    ap.add_argument("--px4-clock-drift-ppm", default=None, help="the launcher's run option")
    ap.add_argument("--px4-clock-steps", nargs="+", default=None, metavar="T,S",
                    help="the launcher's run option (joined with ';')")
    ap.add_argument("--expect-jumps", type=int, default=0)
    args = ap.parse_args()
    root = Path(args.root)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    c = Checks()

    offline = offline_settling(args, out)
    c.check("offline figure", offline is not None, f"pendant-offline --estimator ekf settles at {offline} s")
    if offline is None:
        return 1
    bound = args.factor * offline

    options = {"fc": "px4", "fc_dds": args.fc_dds, "px4_clock_offset_s": args.px4_clock_offset_s,
               "px4_clock_drift_ppm": args.px4_clock_drift_ppm,
               "px4_clock_steps": ";".join(args.px4_clock_steps) if args.px4_clock_steps else None}
    run = out / "run"
    run.mkdir(parents=True, exist_ok=True)
    opts = scenario.RunOptions(out=str(run), bin=str(Path(args.bin).resolve()),
                               platform=args.platform, controller=args.controller, dds=args.dds,
                               bus="none", duration=args.duration, options=options,
                               start_order=PX4_FIRST, start_delay=1.0)
    log(f"running the launcher: --dds {args.dds} " + " ".join(
        f"--{k.replace('_', '-')} {v}" for k, v in options.items() if v is not None))
    t0 = time.monotonic()
    ok = scenario.run(opts).ok
    analysis.summarize(run, plots=False)
    log(f"timed run: ok {ok} after {time.monotonic() - t0:.1f} s; load {os.getloadavg()}")
    try:
        summary = json.loads((run / "summary.json").read_text())
        stack = json.loads((run / "stack.json").read_text())
    except FileNotFoundError as e:
        c.check("run files", False, str(e))
        return 1
    services = {}
    if (run / "services.json").exists():
        services = (json.loads((run / "services.json").read_text()) or {}).get("services", {})

    def counter(svc, name):
        return services.get(svc, {}).get("counters", {}).get(name)

    # The host first: a loop that is not run in real time says nothing about the stack (as
    # tests/integration/stack_test.py): plant_sim's ticks over 50 ms late, esc_output's commands
    # zeroed as stale or timed out. Either over its limit is a skip with the figure, not a failure.
    overruns = summary.get("plant_counters", {}).get("overruns") or 0
    sent = counter("esc_output", "commands") or 0
    missed = sum(counter("esc_output", k) or 0 for k in ("stale_source", "timeouts"))
    uptime = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    log(f"host: plant_sim {overruns} ticks > 50 ms late; esc_output zeroed {missed} of {sent} "
        f"commands as stale or timed out; {uptime}")
    if overruns > 20 or (sent and missed > 0.05 * sent):
        log(f"SKIP: the host did not keep the loop in real time (limits: 20 late ticks, 5 % of "
            f"commands); settling was {summary.get('settling_time_s')} s against a bound of "
            f"{bound:.3f} s")
        return SKIP
    c.check("stack run completed", bool(stack.get("ok")), f"stack.json ok = {stack.get('ok')}")
    ran = summary.get("duration_s", 0.0)
    c.check("plant_sim ran from the arm to the end", ran >= 0.8 * args.duration,
            f"{ran:.2f} s of {args.duration} s; overruns {summary.get('plant_counters', {}).get('overruns')}")
    restarts = stack.get("restarts", {})
    c.check("no process restarted", all(v == 0 for v in restarts.values()), str(restarts))
    nonfinite = {"plant_sim": summary.get("plant_counters", {}).get("non_finite_state"),
                 "controller": counter("controller", "non_finite_out"),
                 "esc_output": counter("esc_output", "non_finite")}
    c.check("nothing non-finite", all(v in (0, None) for v in nonfinite.values()), str(nonfinite))
    settle = summary.get("settling_time_s")
    c.check("damped within 1.5 x offline", settle is not None and settle <= bound,
            f"settling {settle} s, bound {bound:.3f} s = {args.factor} x offline {offline} s; "
            f"final q {[round(v, 4) for v in summary.get('final_q_rad', [])]}")
    px4 = summary.get("px4", {})
    c.check("plant_sim ran the PX4 side on the vendor asked", px4.get("vendor") == args.fc_dds,
            f"px4.vendor {px4.get('vendor')}")
    wall = summary.get("duration_s", 0.0)
    hb = px4.get("heartbeats_rx", 0)
    c.check("offboard heartbeat >= 2 Hz", wall > 0 and hb >= 2.0 * wall,
            f"{hb} OffboardControlMode in {wall:.1f} s of run (plus the time before the arm)")
    c.check("offboard never lost", px4.get("offboard_losses") == 0 and px4.get("offboard_entries", 0) >= 1,
            f"entries {px4.get('offboard_entries')}, losses {px4.get('offboard_losses')}")
    c.check("ActuatorMotors applied", px4.get("motors_applied", 0) > 100 * wall,
            f"{px4.get('motors_applied')} applied, {px4.get('motors_nan')} all-NaN of {px4.get('motors_rx')}")
    lat = px4.get("latency", {})
    log(f"figure: attitude -> ActuatorMotors p50 {lat.get('p50_us', 0):.0f} us, p99 "
        f"{lat.get('p99_us', 0):.0f} us over {lat.get('samples')} samples (load {os.getloadavg()[0]:.1f})")
    jumps = counter("imu_ingest", "px4_clock_jumps")
    refused = {k: counter("imu_ingest", k) for k in ("px4_clock_outliers", "time_backwards",
                                                     "from_future", "stale", "duplicate")}
    c.check(f"imu_ingest counted {args.expect_jumps} PX4 clock jumps", jumps == args.expect_jumps,
            f"px4_clock_jumps {jumps}; {refused}")
    if args.expect_jumps:
        n = (refused["time_backwards"] or 0) + (refused["from_future"] or 0) + (refused["stale"] or 0)
        c.check("samples across a jump refused and counted", n >= args.expect_jumps, str(refused))
    log("PASS" if not c.failed else f"FAIL: {', '.join(c.failed)}")
    return 0 if not c.failed else 1


if __name__ == "__main__":
    sys.exit(main())
