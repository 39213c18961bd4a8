#!/usr/bin/env python3
"""Latency of the closed loop with a simulated PX4 on uXRCE-DDS (issue 18): a benchmark.

  bench/px4_latency/px4_latency.py --bin build/release/bin [--duration 20] [--abba]
                                   [--out bench/results/px4_latency.json]

Runs the launcher with `--fc px4` (plant_sim --fc px4, imu_ingest --fc px4, esc_output
--output px4) for each vendor pairing: the stack on Cyclone DDS with PX4's side on Cyclone DDS, both
on Fast DDS, and the stack on Cyclone DDS with PX4's side on Fast DDS (as with the Micro XRCE-DDS
Agent). The figure is plant_sim's: vehicle_attitude written by the simulated PX4 -> the
ActuatorMotors naming that sample's timestamp_sample received back, on plant_sim's CLOCK_MONOTONIC
(imu_ingest -> estimator -> controller -> esc_output in between, and PX4's clock mapping). --abba
runs the pairings forwards then backwards (load drifts on a shared machine). Prints the figures and
writes the JSON schema of bench/README.md (HELPERS: id, title, command, date, commit, host, uml,
tables, notes). Never fails because the machine is slow.
"""
import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "launch"))
from pendant_launch import analysis, scenario  # noqa: E402
PAIRINGS = [("cyclonedds", "cyclonedds"), ("fastdds", "fastdds"), ("cyclonedds", "fastdds")]


def cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def run_one(args, stack_dds, fc_dds, out):
    """One timed run of the launcher (`--fc px4 --fc-dds FC`, no bus) and its analysis."""
    os.environ.setdefault("PENDANT_DOMAIN", "211")
    out.mkdir(parents=True, exist_ok=True)
    opts = scenario.RunOptions(out=str(out), bin=str(Path(args.bin).resolve()),
                               platform=args.platform, controller=args.controller, dds=stack_dds,
                               bus="none", duration=args.duration,
                               options={"fc": "px4", "fc_dds": fc_dds},
                               start_order="plant_sim,esc_output,controller,estimator,imu_ingest",
                               start_delay=1.0)
    load = os.getloadavg()[0]
    scenario.run(opts)
    analysis.summarize(out, plots=False)
    s = json.loads((out / "summary.json").read_text())
    lat = s.get("px4", {}).get("latency", {})
    return {"stack": stack_dds, "fc": fc_dds, "load": load, "samples": lat.get("samples", 0),
            "p50": lat.get("p50_us", 0.0), "p90": lat.get("p90_us", 0.0),
            "p99": lat.get("p99_us", 0.0), "max": lat.get("max_us", 0.0),
            "settling": s.get("settling_time_s")}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=str(ROOT / "build" / "release" / "bin"))
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--platform", default="pt")
    ap.add_argument("--controller", default="lqr")
    ap.add_argument("--abba", action="store_true")
    ap.add_argument("--loaded-by", default="", help="e.g. '7 other builds': goes into host")
    ap.add_argument("--work", default=str(ROOT / "out" / "px4_latency"))
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "px4_latency.json"))
    args = ap.parse_args()
    order = PAIRINGS + (list(reversed(PAIRINGS)) if args.abba else [])
    rows = []
    for i, (stack_dds, fc_dds) in enumerate(order):
        r = run_one(args, stack_dds, fc_dds, Path(args.work) / f"{i}_{stack_dds}_{fc_dds}")
        rows.append(r)
        print(f"stack {stack_dds:10s} PX4 side {fc_dds:10s}: p50 {r['p50']:7.0f} us  p90 {r['p90']:7.0f}"
              f"  p99 {r['p99']:7.0f}  max {r['max']:7.0f}  ({r['samples']} samples, settled "
              f"{r['settling']} s, load {r['load']:.1f})", flush=True)
    uptime = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    table = {"caption": "vehicle_attitude written (simulated PX4) -> ActuatorMotors for that sample "
                        "received back, us (plant_sim's CLOCK_MONOTONIC), 500 Hz, "
                        f"{args.platform} / {args.controller}, {args.duration:.0f} s per run",
             "columns": ["stack DDS", "PX4 side DDS", "samples", "p50 us", "p90 us", "p99 us",
                         "max us", "settling s", "load avg at start"],
             "rows": [[r["stack"], r["fc"], r["samples"], round(r["p50"]), round(r["p90"]),
                       round(r["p99"]), round(r["max"]),
                       None if r["settling"] is None else round(r["settling"], 3),
                       round(r["load"], 1)] for r in rows]}
    doc = {"id": "px4_latency",
           "title": "Closed-loop latency with a simulated PX4 on uXRCE-DDS (--fc px4)",
           "command": "bench/px4_latency/px4_latency.py --bin build/release/bin --duration "
                      f"{args.duration:g}" + (" --abba" if args.abba else ""),
           "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
           "commit": commit,
           "host": f"{os.cpu_count()} cores, {cpu_model()}, Linux {platform.release()}; "
                   + (f"loaded by {args.loaded_by}; " if args.loaded_by else "") + uptime,
           "uml": False,
           "tables": [table],
           "notes": ["The chain: plant_sim (PX4 side) -> imu_ingest --fc px4 (clock mapping, "
                     "frames, validation) -> estimator -> controller -> esc_output --output px4 -> "
                     "plant_sim. No CAN bus in this path (PX4 drives its ESCs itself).",
                     "Medians of all runs: p50 " + str(round(statistics.median(r["p50"] for r in rows)))
                     + " us, p99 " + str(round(statistics.median(r["p99"] for r in rows))) + " us.",
                     "The machine is shared (see the load averages): tails are the machine's as "
                     "much as the stack's."]}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {args.out}; {uptime}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
