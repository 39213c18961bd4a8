#!/usr/bin/python3
"""Smoke test of deploy/latency (ctest latency_smoke_test, ~15 s): a 3 s DDS-only run natively, then
checks (real checks, each failure printed; no bare assert) that latency.json has the issue's keys,
that the sample count matches the 500 Hz rate over the counted time, that every counted sample is answered or counted lost, and that the plots and the
per-process figures exist. No latency bound: this machine's speed is not under test.

  tools/latency/smoke_test.py BIN_DIR OUT_DIR"""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
failures = 0


def check(ok, what):
    """A real check (bare assert is gone under python3 -O): prints every failure, counts it."""
    global failures
    if not ok:
        failures += 1
        print(f"FAIL: {what}", flush=True)
    return ok


bin_dir, out = sys.argv[1], Path(sys.argv[2])
DURATION, RATE = 3.0, 500.0
r = subprocess.run([str(ROOT / "deploy" / "latency"), "--dds-only", "--duration", str(DURATION),
                    "--rate", str(RATE), "--ddsperf-seconds", "1", "--bin", bin_dir, "--out", str(out)])
if r.returncode != 0:
    sys.exit(f"FAIL: deploy/latency exited {r.returncode}")
doc = json.loads((out / "latency.json").read_text())
keys = ["samples", "lost", "p50_us", "p90_us", "p99_us", "p999_us", "max_us", "deadline_misses",
        "hops", "rate_hz", "dds", "can", "ddsperf", "processes"]
missing = [k for k in keys if k not in doc]
if not check(not missing, f"latency.json lacks {missing}"):
    sys.exit(1)
# The counted samples span at least the armed duration less the end margin, at the sensor rate.
check(doc["samples"] >= 0.9 * RATE * (DURATION - 0.2), f"{doc['samples']} samples in {DURATION} s")
check(0 <= doc["lost"] <= doc["deadline_misses"] <= doc["samples"], doc)
for hop in ("ingest", "estimator", "controller", "esc_output"):
    h = doc["hops"][hop]
    check(h["samples"] > 0 and 0 < h["p50_us"] <= h["p99_us"] <= h["max_us"], (hop, h))
    check(h["p50_us"] <= doc["max_us"], (hop, h, doc["max_us"]))  # a hop is part of the whole
check(doc["can"] == "none" and "can" not in doc["hops"], doc["can"])
check("median_us" in doc["ddsperf"], doc["ddsperf"])
for name in ("imu_ingest", "estimator", "controller", "esc_output", "plant_sim"):
    p = doc["processes"].get(name)
    check(p and p["cpu_s"] > 0 and p["peak_rss_kb"] > 0, (name, p))
for png in ("latency_histogram.png", "latency_timeseries.png"):
    check((out / png).exists() and (out / png).stat().st_size > 1000, png)
if failures:
    sys.exit(f"FAIL: {failures} check(s) failed")
print(f"latency smoke OK: {doc['samples']} samples, p50 {doc['p50_us']} us, {doc['lost']} lost")
