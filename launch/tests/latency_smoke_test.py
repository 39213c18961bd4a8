#!/usr/bin/python3
"""Smoke test of `pendant latency` (ctest launch_latency_smoke_test, ~15 s): a 3 s run without a
bus (--bus none) natively, through the launcher's own entry point; then checks that latency.json has
the documented keys, that the sample count matches the 500 Hz rate over the counted time, that every
counted sample is answered or counted lost, that every hop is part of the whole, and that the plots
and the per-process figures exist. No latency bound: this machine's speed is not under test.

  latency_smoke_test.py BIN_DIR OUT_DIR"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from pendant_launch import cli  # noqa: E402

bin_dir, out = sys.argv[1], Path(sys.argv[2])
DURATION, RATE = 3.0, 500.0
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + str(what), flush=True)
    if not ok:
        failures.append(what)
    return ok


rc = cli.main(["latency", "--bus", "none", "--duration", str(DURATION), "--rate", str(RATE),
               "--ddsperf-seconds", "1", "--bin", bin_dir, "--out", str(out)])
check(rc == 0, f"pendant latency exited {rc}")
doc = json.loads((out / "latency.json").read_text())
keys = ["samples", "lost", "p50_us", "p90_us", "p99_us", "p999_us", "max_us", "deadline_misses",
        "hops", "rate_hz", "dds", "can", "ddsperf", "processes", "definition"]
check(all(k in doc for k in keys), f"latency.json has {keys} (lacks {[k for k in keys if k not in doc]})")
# The counted samples span at least the armed duration less the end margin, at the sensor rate.
check(doc.get("samples", 0) >= 0.9 * RATE * (DURATION - 0.2),
      f"{doc.get('samples')} samples in {DURATION} s at {RATE} Hz")
check(0 <= doc.get("lost", -1) <= doc.get("deadline_misses", -1) <= doc.get("samples", -1),
      f"lost {doc.get('lost')} <= deadline misses {doc.get('deadline_misses')} <= samples")
for hop in ("ingest", "estimator", "controller", "esc_output"):
    h = doc.get("hops", {}).get(hop, {})
    check(h.get("samples", 0) > 0 and 0 < h["p50_us"] <= h["p99_us"] <= h["max_us"]
          and h["p50_us"] <= doc["max_us"], f"hop {hop}: {h} (part of the whole)")
check(doc.get("can") == "none" and "can" not in doc.get("hops", {}), f"bus {doc.get('can')}")
check("median_us" in doc.get("ddsperf", {}), f"ddsperf {doc.get('ddsperf')}")
for name in ("imu_ingest", "estimator", "controller", "esc_output", "plant_sim"):
    p = doc.get("processes", {}).get(name)
    check(p and p["cpu_s"] > 0 and p["peak_rss_kb"] > 0, f"{name}: {p}")
for f in ("latency_histogram.png", "latency_timeseries.png", "summary.json", "latency.csv"):
    check((out / f).exists() and (out / f).stat().st_size > 50, f"{f} written")
print(f"latency smoke: {doc.get('samples')} samples, p50 {doc.get('p50_us')} us, "
      f"{doc.get('lost')} lost; {len(failures)} failures")
sys.exit(1 if failures else 0)
