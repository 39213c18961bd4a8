#!/usr/bin/env python3
"""The loop's end-to-end latency (500 Hz, or --rate) in two modes side by side, by default without
and with the vehicle's real-time profile (`--modes default,composed`: separate processes against the
composed form): `pendant latency --bus none` (DDS only, natively; sensor sample -> esc_output's
MotorThrusts publish) per vendor, in the order A, B, B, A (ABBA: a linear drift of the machine's
load cancels between the two modes), each with ddsperf's one-way figure of the same moment. Writes
bench/results/loop_latency.json (or --result FILE, whose stem is the result's id).

    bench/loop/loop_latency.py [--duration 60] [--dds cyclonedds,fastdds,mixed] [--bin DIR]
        [--modes A,B of: default realtime composed composed_realtime composed_chain_realtime]
        [--rate HZ] [--result FILE]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench" / "delay"))
import common  # noqa: E402  (host line, commit, the results schema)

# Debian's interpreter (the launcher needs its PyYAML and matplotlib), as the launcher runs itself.
PYTHON = "/usr/bin/python3" if Path("/usr/bin/python3").exists() else sys.executable
FLAGS = {"default": [], "realtime": ["--realtime"], "composed": ["--composed"],
         "composed_realtime": ["--composed", "--realtime"],
         "composed_chain_realtime": ["--composed", "--chain", "--realtime"]}
HOPS = ["ingest", "estimator", "controller", "esc_output"]


def label(mode):
    return " ".join(FLAGS[mode]) or "default"
VENDOR = {"cyclonedds": "Cyclone DDS", "fastdds": "Fast DDS", "mixed": "mixed"}


def one_run(args, vendor, mode, out):
    cmd = [PYTHON, "-m", "pendant_launch", "latency", "--bus", "none", "--dds", vendor,
           "--duration", str(args.duration), "--rate", f"{args.rate:g}", "--no-record", "--bin", args.bin,
           "--out", str(out)]
    cmd += FLAGS[mode]
    env = dict(os.environ, PYTHONPATH=str(ROOT / "launch"))
    print(f"== {vendor} {mode}: {common.uptime()}", flush=True)
    subprocess.run(cmd, cwd=ROOT, env=env, check=False)
    try:
        return json.loads((out / "latency.json").read_text())
    except (OSError, ValueError):
        return {}


def median_of(runs, key):
    values = [r[key] for r in runs if r.get(key) is not None]
    return round(statistics.median(values)) if values else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(ROOT / "build" / "release" / "bin"))
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--dds", default="cyclonedds,fastdds,mixed")
    ap.add_argument("--out", default=str(ROOT / "out" / "bench_loop"))
    ap.add_argument("--modes", default="default,realtime", help="A,B of: " + ", ".join(FLAGS))
    ap.add_argument("--result", default=str(ROOT / "bench" / "results" / "loop_latency.json"))
    ap.add_argument("--rate", type=float, default=500.0,
                    help="the simulated flight controller's attitude rate, Hz (the loop's rate)")
    args = ap.parse_args()
    a, b = args.modes.split(",")
    order = [a, b, b, a]
    os.environ.setdefault("PENDANT_DOMAIN", "205")  # and 206 for ddsperf
    rows, cpu_rows, hop_rows = [], [], []
    for vendor in args.dds.split(","):
        runs = {a: [], b: []}
        for i, mode in enumerate(order):
            runs[mode].append(one_run(args, vendor, mode, Path(args.out) / f"{vendor}-{i}-{mode}"))
        for mode in (a, b):
            rs = [r for r in runs[mode] if r.get("samples")]
            samples = sum(r["samples"] for r in rs)
            lost = sum(r.get("lost", 0) for r in rs)
            misses = sum(r.get("deadline_misses", 0) for r in rs)
            ddsperf = [r["ddsperf"]["median_us"] for r in rs if "median_us" in r.get("ddsperf", {})]
            # Each figure is the median over the mode's two runs of that run's percentile.
            rows.append([VENDOR[vendor], label(mode),
                         median_of(rs, "p50_us"), median_of(rs, "p90_us"), median_of(rs, "p99_us"),
                         median_of(rs, "p999_us"),
                         max((r.get("max_us") or 0 for r in rs), default=None),
                         samples, lost, misses,
                         round(statistics.median(ddsperf)) if ddsperf else None])
            hop_rows.append([VENDOR[vendor], label(mode)] + [
                round(statistics.median(r["hops"][h]["p50_us"] for r in rs))
                if rs and all(h in r.get("hops", {}) for r in rs) else None for h in HOPS])
            cpu = {}
            for r in rs:
                for name, p in (r.get("processes") or {}).items():
                    cpu.setdefault(name, []).append(p["cpu_s"] / max(r.get("duration_s", 1), 1e-9))
            services = ["imu_ingest", "estimator", "controller", "esc_output"]
            services += ["pendant-composed"]  # the four as one process (--composed)
            share = sum(statistics.median(cpu[n]) for n in services if n in cpu)
            cpu_rows.append([VENDOR[vendor], rows[-1][1], round(100 * share, 1)])
    notes = [f"Each mode ran twice per vendor in the order {a}, {b}, {b}, {a}; "
             "a percentile is the median of the two runs' own percentiles, max the larger max, "
             "samples/lost/misses the sums. 'Lost': a sensor sample whose command never reached "
             f"esc_output; a deadline miss: end to end above the {1e6 / args.rate:g} us period.",
             "--composed: the four services as threads of one pendant-composed process "
             "(services/composed). --realtime: the vehicle config's real-time profile (services.*.realtime: SCHED_FIFO "
             "85 esc_output .. 70 imu_ingest, memory locked, no CPU pinning on 2 cores); default: "
             "the simulation overlay's default scheduler. plant_sim (the simulated flight "
             "controller) runs on the default scheduler in both.",
             "ddsperf: Cyclone's ping/pong at the loop's rate just before each run (one way = "
             "RTT / 2), the DDS floor of one hop; the chain has four DDS hops.",
             common.uptime()]
    if "composed_chain_realtime" in (a, b):
        notes.insert(2, "--chain: each stage of the sample path also runs on the thread of the "
                        "stage before it, right after that stage's write (services/composed, "
                        "service_node.hpp 'Chaining'): no thread hand-off from imu_ingest to "
                        "esc_output; the first hop (plant_sim -> imu_ingest) is a process "
                        "boundary and stays one.")
    title = {("default", "realtime"): "with and without the real-time profile",
             ("default", "composed"): "as separate processes and composed in one",
             ("realtime", "composed_realtime"): "as separate processes and composed in one, both "
                                                "with the real-time profile",
             ("composed_realtime", "composed_chain_realtime"): "composed, with and without chaining "
                                                               "the stages on one thread, both with "
                                                               "the real-time profile",
             ("realtime", "composed_chain_realtime"): "as separate processes and composed with the "
                                                      "stages chained on one thread, both with the "
                                                      "real-time profile",
             }.get((a, b), f"{label(a)} and {label(b)}")
    common.write_result(
        args.result, Path(args.result).stem,
        f"The {args.rate:g} Hz loop {title} (DDS only, natively)",
        f"bench/loop/loop_latency.py --duration {args.duration:g} --dds {args.dds} "
        f"--modes {args.modes}" + (f" --rate {args.rate:g}" if args.rate != 500.0 else "")
        + ("" if Path(args.result).stem == "loop_latency"
           else f" --result bench/results/{Path(args.result).name}"),
        [{"caption": f"Sensor sample -> esc_output's MotorThrusts publish, {args.duration:g} s "
                     f"runs at {args.rate:g} Hz",
          "columns": ["vendor", "mode", "p50 us", "p90 us", "p99 us", "p99.9 us", "max us",
                      "samples", "lost", "deadline misses", "ddsperf one way median us"],
          "rows": rows},
         {"caption": "Median per hop, us (ingest: attitude publish -> measurement publish; "
                     "estimator: -> estimate; controller: -> wrench; esc_output: -> MotorThrusts; "
                     "launch/pendant_launch/analysis.py)",
          "columns": ["vendor", "mode"] + HOPS, "rows": hop_rows},
         {"caption": "CPU of the four services (utime + stime over the run, % of one core)",
          "columns": ["vendor", "mode", "services' CPU %"], "rows": cpu_rows}],
        notes, uml=False)


if __name__ == "__main__":
    main()
