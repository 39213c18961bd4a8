#!/usr/bin/env python3
"""The stack's loop latency with and without DDS Security, side by side (issue 20).

  bench/security/security_latency.py [--dds cyclonedds|fastdds] [--duration 20] [--rounds 1]
                                     [--bin build/release/bin] [--out out/security_latency]
                                     [--json bench/results/security_latency.json]

Runs the whole stack closed on plant_sim (`pendant sim --bus none --no-record`: DDS only, natively,
no recorder in either arm) in the order plain, secure, secure, plain (ABBA, --rounds times) and
takes from plant_sim's trace, for every attitude sample the stack answered, the time from the
sample's publish time to the publish time of esc_output's MotorThrusts computed from it (four DDS
hops: attitude, measurement, estimate, wrench; the header's in-band hop trace, one host's
CLOCK_MONOTONIC), and each hop. The secure runs use a folder made by
deploy/security/pendant-security (governance: the wrench and thrusts encrypted, sensors,
measurement and estimate signed; with --dds fastdds every topic encrypted). Pooled medians and
tails per mode go to --json (bench/results schema). Run it inside a network namespace of its own
on a shared machine (`unshare --net` with lo up), and read the figures with the load printed
beside them.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(ROOT / "launch"))
from pendant_launch.analysis import percentile  # noqa: E402
HOPS = ["measurement", "estimate", "wrench", "thrusts"]  # upstream_1.. and the report itself


def log(msg):
    print(f"[security_latency] {msg}", flush=True)


def pct(values, q):
    """The q-quantile (q in [0, 1]) by the launcher's one definition (launch/pendant_launch)."""
    return percentile(values, 100.0 * q)


def read_trace(path, skip_s=1.0):
    """End-to-end and per-hop latencies (us) of the answered samples, without the first skip_s."""
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if int(r["zero_reason"]) != 0 or int(r["upstream_count"]) < 4:
                continue
            up = [int(r[f"upstream_{i}_ns"]) for i in range(4)] + [int(r["published_ns"])]
            rows.append(up)
    if not rows:
        return {"e2e": [], **{h: [] for h in HOPS}}
    t0 = rows[0][0] + int(skip_s * 1e9)
    rows = [u for u in rows if u[0] >= t0]
    out = {"e2e": [(u[4] - u[0]) / 1e3 for u in rows]}
    for i, h in enumerate(HOPS):
        out[h] = [(u[i + 1] - u[i]) / 1e3 for u in rows]
    return out


def run_once(args, mode, index, security_dir):
    out = Path(args.out) / f"{index:02d}_{mode}"
    argv = [sys.executable, "-m", "pendant_launch", "sim", "--bin", args.bin,
            "--platform", "pt", "--controller", "lqr", "--dds", args.dds, "--bus", "none",
            "--swap-at", "0", "--duration", str(args.duration), "--out", str(out),
            "--no-record"]  # both arms alike: the recorder's own cost is bench/recorder's
    if mode == "secure":
        argv += ["--secure", str(security_dir)]
    log(f"run {index}: {mode}")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "launch"))
    env.pop("PENDANT_SECURITY_DIR", None)
    rc = subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                        timeout=args.duration + 180).returncode
    trace = out / "trace_thrusts.csv"
    if rc != 0 or not trace.exists():
        raise SystemExit(f"security_latency: run {index} ({mode}) failed ({rc}); see {out}/logs")
    summary = json.loads((out / "summary.json").read_text())
    return read_trace(trace), summary, os.getloadavg()[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dds", default="cyclonedds", choices=["cyclonedds", "fastdds"])
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--bin", default=str(ROOT / "build" / "release" / "bin"))
    ap.add_argument("--out", default=str(ROOT / "out" / "security_latency"))
    ap.add_argument("--json", default=str(ROOT / "bench" / "results" / "security_latency.json"))
    args = ap.parse_args()
    Path(args.out).mkdir(parents=True, exist_ok=True)
    sec = Path(args.out) / "security"
    subprocess.run([sys.executable, str(ROOT / "deploy" / "security" / "pendant-security"), "init",
                    str(sec), "--dds", args.dds, "--force", "--name", "bench"], check=True,
                   stdout=subprocess.DEVNULL)
    pooled = {m: {"e2e": [], **{h: [] for h in HOPS}} for m in ("plain", "secure")}
    per_run = []
    order = ["plain", "secure", "secure", "plain"] * args.rounds
    for i, mode in enumerate(order):
        lat, summary, load = run_once(args, mode, i, sec)
        for k, v in lat.items():
            pooled[mode][k] += v
        per_run.append([i, mode, len(lat["e2e"]), round(pct(lat["e2e"], 0.5) or 0),
                        round(pct(lat["e2e"], 0.99) or 0), summary.get("settling_time_s"),
                        round(load, 1)])
        log(f"  {len(lat['e2e'])} samples, p50 {pct(lat['e2e'], 0.5)} us, "
            f"p99 {pct(lat['e2e'], 0.99)} us, settled {summary.get('settling_time_s')} s, "
            f"load {load:.1f}")
    rows = []
    for mode in ("plain", "secure"):
        e = pooled[mode]["e2e"]
        rows.append([mode, len(e), round(pct(e, 0.5) or 0), round(pct(e, 0.9) or 0),
                     round(pct(e, 0.99) or 0), round(max(e) if e else 0)]
                    + [round(pct(pooled[mode][h], 0.5) or 0) for h in HOPS])
    uptime = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    model = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo")
                  if line.startswith("model name")), "unknown CPU")
    doc = {"id": "security_latency" + ("" if args.dds == "cyclonedds" else "_" + args.dds),
           "title": f"Loop latency with and without DDS Security ({args.dds})",
           "command": "bench/security/security_latency.py --dds "
                      f"{args.dds} --duration {args.duration:g} --rounds {args.rounds} "
                      "(in a network namespace of its own)",
           "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "commit": commit,
           "host": f"{os.cpu_count()} cores, {model}, Linux {os.uname().release} (load average "
                   f"{os.getloadavg()[0]:.1f} at the end)",
           "uml": False,
           "tables": [{"caption": "attitude sample published -> esc_output's MotorThrusts "
                       "published, pooled over the runs of each mode (us); hop medians",
                       "columns": ["security", "samples", "p50", "p90", "p99", "max",
                                   "hop measurement p50", "hop estimate p50", "hop wrench p50",
                                   "hop thrusts p50"],
                       "rows": rows},
                      {"caption": "the runs in order (ABBA)",
                       "columns": ["run", "security", "samples", "p50 us", "p99 us",
                                   "settling s", "load average"],
                       "rows": per_run}],
           "notes": ["pt / lqr, pendant sim --bus none --no-record (no CAN hop, no recorder), "
                     f"{args.duration:g} s per run, the first second after arming left out",
                     "secure: authentication PKI-DH (EC P-256), access control, AES-GCM on "
                     + ("every topic (a Fast DDS folder: deploy/security/README.md)"
                        if args.dds == "fastdds" else
                        "the command topics and GMAC signatures on the sensor and estimate "
                        "topics"),
                     f"uptime at the end: {uptime}"]}
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(doc, indent=2) + "\n")
    for r in rows:
        log(f"{r[0]:<6} {r[1]} samples: p50 {r[2]} us, p90 {r[3]} us, p99 {r[4]} us, max {r[5]} us")
    log(f"wrote {args.json}; {uptime}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
