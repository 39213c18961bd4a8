#!/usr/bin/env python3
"""DDS ping-pong benchmark: pendant::dds for each vendor pairing, and ddsperf in the same run.

  run_pingpong.py --bin build/release/bin [--seconds 5] [--rate 500] [--domain 180] [--out file.json]

Pairings (ping-pong): C-C, F-F, C-F, F-C (C = Cyclone DDS, F = Fast DDS), ~270-byte LatencyTrace at
500 Hz, reliable "stream" profile, waiting in a WaitSet. Then Cyclone's ddsperf ping/pong, 200-byte
payload at the same rate, in waitset mode (like ours) and listener mode. ddsperf prints RTT/2; this
script doubles it so the columns are all round trips. A benchmark: it reports, it never fails on
speed (exit status is non-zero only if a process could not run).
"""
import argparse
import json
import os
import platform
import re
import signal
import statistics
import subprocess
import sys
import time

VENDOR = {"C": "cyclonedds", "F": "fastdds"}


def run_pair(args, ping_v, pong_v, domain):
    exe = os.path.join(args.bin, "pendant_dds_pingpong")
    label = f"{ping_v}-{pong_v}"
    out = os.path.join(args.workdir, f"pingpong_{label}.json")
    pong = subprocess.Popen([exe, "pong", "--dds", VENDOR[pong_v], "--domain", str(domain)])
    try:
        r = subprocess.run([exe, "ping", "--dds", VENDOR[ping_v], "--domain", str(domain),
                            "--rate", str(args.rate), "--count", str(int(args.rate * args.seconds)),
                            "--label", label, "--json", out], timeout=args.seconds * 4 + 60)
    finally:
        pong.send_signal(signal.SIGTERM)
        try:
            pong.wait(10)
        except subprocess.TimeoutExpired:
            pong.kill()
    if r.returncode != 0:
        print(f"{label}: ping exited {r.returncode}", file=sys.stderr)
        return None
    with open(out, encoding="utf-8") as fh:
        return json.load(fh)


LINE = re.compile(r"size (\d+) mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us "
                  r"99% ([\d.]+)us max ([\d.]+)us cnt (\d+)")


def run_ddsperf(args, mode, domain):
    """ddsperf ping/pong; returns round-trip figures (2x what ddsperf prints) in us."""
    pong = subprocess.Popen(["ddsperf", "-i", str(domain), "-D", str(args.seconds + 5), "pong", mode],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        r = subprocess.run(["ddsperf", "-i", str(domain), "-D", str(args.seconds), "ping",
                            f"{int(args.rate)}Hz", "size", "200", mode],
                           capture_output=True, text=True, timeout=args.seconds + 60)
    finally:
        pong.send_signal(signal.SIGTERM)
        try:
            pong.wait(10)
        except subprocess.TimeoutExpired:
            pong.kill()
    rows = [m for m in (LINE.search(l) for l in r.stdout.splitlines()) if m]
    if not rows:
        print(f"ddsperf {mode}: no figures in its output:\n{r.stdout}{r.stderr}", file=sys.stderr)
        return None
    # Per-second intervals: median of the interval medians, worst p99 and max; x2 for round trip.
    med = statistics.median(float(m.group(4)) for m in rows) * 2
    p99 = max(float(m.group(6)) for m in rows) * 2
    mx = max(float(m.group(7)) for m in rows) * 2
    cnt = sum(int(m.group(8)) for m in rows)
    return {"label": f"ddsperf {mode}", "samples": cnt, "rtt_us": {"median": med, "p99": p99, "max": mx},
            "note": "ddsperf prints RTT/2; doubled here. Intervals of 1 s: median of medians, worst p99/max."}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True, help="folder with pendant_dds_pingpong")
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--rate", type=float, default=500.0)
    ap.add_argument("--domain", type=int, default=180)
    ap.add_argument("--out", default="dds_pingpong.json")
    args = ap.parse_args()
    args.workdir = os.path.dirname(os.path.abspath(args.out))
    os.makedirs(args.workdir, exist_ok=True)
    results = []
    domain = args.domain
    for pair in ("CC", "FF", "CF", "FC"):
        res = run_pair(args, pair[0], pair[1], domain)
        domain += 1
        if res:
            results.append(res)
    for mode in ("waitset", "listener"):
        res = run_ddsperf(args, mode, domain)
        domain += 1
        if res:
            results.append(res)
    ref = next((r for r in results if r["label"] == "ddsperf waitset"), None)
    print(f"\nround trip, {args.rate:.0f} Hz, {args.seconds:.0f} s each, {platform.node()} "
          f"({os.cpu_count()} cores), {time.strftime('%Y-%m-%d %H:%M:%S')}")
    print(f"{'pairing':<18}{'median us':>11}{'p99 us':>11}{'max us':>11}{'median/ddsperf ws':>19}")
    for r in results:
        ratio = r["rtt_us"]["median"] / ref["rtt_us"]["median"] if ref else float("nan")
        r["median_ratio_to_ddsperf_waitset"] = ratio
        print(f"{r['label']:<18}{r['rtt_us']['median']:>11.1f}{r['rtt_us']['p99']:>11.1f}"
              f"{r['rtt_us']['max']:>11.1f}{ratio:>19.2f}")
    doc = {"benchmark": "dds_pingpong", "rate_hz": args.rate, "seconds": args.seconds,
           "machine": {"host": platform.node(), "cores": os.cpu_count(), "kernel": platform.release()},
           "results": results}
    with open(args.out, "w", encoding="utf-8") as fh:
        json.dump(doc, fh, indent=2)
    print(f"wrote {args.out}")
    return 0 if len(results) == 6 else 1


if __name__ == "__main__":
    sys.exit(main())
