#!/usr/bin/env python3
"""The recorder's cost on the loop, side by side, and its data rate -> bench/results/recorder.json.

Runs the stack (pendant_launch's timed run, --bus none: DDS only, natively) ROUNDS times in ABBA order:
  A  without the recorder (--no-record),
  B  with it (pendant-record on every topic, as `./deploy/pendant sim` runs it).
Both arms run the same probe, a pendant-record of the thrust topic alone, from which
pendant_recorder_latency takes the loop's end-to-end latency (sensor sample published -> motor
thrusts published, from the in-band trace in every MotorThrusts header). The B arm's full recording
gives the MB per minute. Medians and tails per arm; the machine and its load are in the JSON.

  bench/recorder/run_recorder_bench.py [--bin build/release/bin] [--duration 20] [--rounds 2]
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "launch"))
from pendant_launch import scenario, stack  # noqa: E402


def one_run(args, record, out):
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PENDANT_DDS=args.dds)
    probe = subprocess.Popen([str(Path(args.bin) / "pendant-record"), "--topics", "pendant/actuation/thrusts",
                              "--out", str(out / "probe.mcap"), "--nice", "0"], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rec = out / "stack" / "run.mcap"
    options = {name: None for name in stack.load().get("options", {})}
    if record:  # as `pendant sim` records by default; arm A is `pendant sim --no-record`
        options["record"] = str(rec)
    options["realtime"] = args.realtime or None  # the vehicle's real-time profile in both arms
    opts = scenario.RunOptions(out=str(out / "stack"), bin=str(Path(args.bin).resolve()), dds=args.dds,
                               bus="none", duration=args.duration, options=options)
    t0 = time.monotonic()
    try:
        ok = scenario.run(opts).ok
    finally:
        probe.terminate()
        probe.wait(20)
    if not ok:
        raise SystemExit(f"stack run failed; logs in {out / 'stack' / 'logs'}")
    wall = time.monotonic() - t0
    lat = json.loads(subprocess.run([str(Path(args.bin) / "pendant_recorder_latency"), str(out / "probe.mcap")],
                                    capture_output=True, text=True, check=True).stdout)
    result = {"record": record, "latency": lat, "wall_s": wall}
    if record:
        info = json.loads(subprocess.run([str(Path(args.bin) / "pendant-record"), "--info", str(rec), "--json"],
                                         capture_output=True, text=True, check=True).stdout)
        span_s = (info["end_ns"] - info["start_ns"]) * 1e-9
        result.update({"bytes": rec.stat().st_size, "span_s": span_s, "messages": info["messages"],
                       "mb_per_min": rec.stat().st_size / 1e6 / span_s * 60.0})
    return result


def host():
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    return f"{os.cpu_count()} cores, {cpu}, Linux {platform.release()}, load {os.getloadavg()[0]:.1f} at start"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=str(ROOT / "build" / "release" / "bin"))
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--rounds", type=int, default=2, help="ABBA blocks")
    ap.add_argument("--dds", default="cyclonedds")
    ap.add_argument("--work", default=str(ROOT / "out" / "bench_recorder"))
    ap.add_argument("--json", default=str(ROOT / "bench" / "results" / "recorder.json"))
    ap.add_argument("--note", action="append", default=[])
    ap.add_argument("--realtime", action="store_true",
                    help="both arms with the vehicle's real-time profile (as a vehicle runs)")
    a = ap.parse_args()
    uptime_start = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    runs = []
    for r in range(a.rounds):
        for i, record in enumerate((False, True, True, False)):
            res = one_run(a, record, Path(a.work) / f"r{r}_{i}_{'B' if record else 'A'}")
            print(("B with   " if record else "A without") + f" recorder: latency p50 {res['latency']['p50_us']:.0f} us, "
                  f"p99 {res['latency']['p99_us']:.0f} us" + (f", {res['mb_per_min']:.2f} MB/min" if record else ""),
                  flush=True)
            runs.append(res)
    uptime_end = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()

    def arm(record, key):
        return [x["latency"][key] for x in runs if x["record"] == record]

    rows = []
    for record, name in ((False, "without recorder (A)"), (True, "with recorder (B)")):
        rows.append([name, sum(1 for x in runs if x["record"] == record),
                     round(statistics.median(arm(record, "p50_us"))), round(statistics.median(arm(record, "p90_us"))),
                     round(statistics.median(arm(record, "p99_us"))), round(max(arm(record, "max_us")))])
    recs = [x for x in runs if x["record"]]
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    doc = {
        "id": Path(a.json).stem,
        "title": f"pendant-record: its cost on the loop (ABBA) and its data rate, {a.dds}"
                 + (", services with the real-time profile" if a.realtime else ""),
        "command": f"bench/recorder/run_recorder_bench.py --duration {a.duration:g} --rounds {a.rounds} --dds {a.dds}"
                   + (" --realtime" if a.realtime else "")
                   + (f" --json bench/results/{Path(a.json).name}" if Path(a.json).name != "recorder.json" else ""),
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "commit": commit,
        "host": host() + f"; uptime at start: {uptime_start}; at end: {uptime_end}",
        "uml": False,
        "tables": [
            {"caption": "Loop end-to-end latency, sensor sample published -> motor thrusts published (us; per arm: "
                        "median over its runs of each run's percentile, max over runs)",
             "columns": ["arm", "runs", "p50", "p90", "p99", "max"], "rows": rows},
            {"caption": "Recording size (every topic, zstd chunks)",
             "columns": ["run", "MB", "span s", "messages", "MB per minute"],
             "rows": [[i + 1, round(x["bytes"] / 1e6, 2), round(x["span_s"], 1), x["messages"],
                       round(x["mb_per_min"], 2)] for i, x in enumerate(recs)]},
        ],
        "notes": [f"{a.rounds} ABBA block(s) of {a.duration:g} s stack runs (pendant_launch, --bus none, "
                  f"{a.dds}); both arms run the same thrust-topic probe recorder the latency is read from.",
                  "The recorder runs at nice 10 with 2 threads (DDS take -> bounded queue -> zstd/writer)."]
        + (["--realtime: the four services SCHED_FIFO 70-85 with memory locked (the vehicle config's "
            "profile), the recorder and plant_sim on the default scheduler."] if a.realtime else [])
        + a.note,
    }
    Path(a.json).parent.mkdir(parents=True, exist_ok=True)
    Path(a.json).write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {a.json}")


if __name__ == "__main__":
    main()
