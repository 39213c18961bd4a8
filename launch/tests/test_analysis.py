#!/usr/bin/python3
"""Unit test of pendant_launch.analysis (the latency join) on a synthetic trace whose latencies are known by
construction: every hop has a fixed, chosen duration, some samples lose their command, some are
slow, and the velocity chain sends commands whose transfer id (velocity seq % 32) collides with a
pending attitude sample's, as it does in the real stack. The expected figures follow from the chosen
durations and the definitions (window, deadline = one period), not from running the analysis.
The per-hop times ride in the reports' in-band hop trace (upstream publish times), as esc_output
writes them; a report that did not come down the whole chain (an injected command) has fewer and
gives an end-to-end figure without hops."""
import json
import sys
import tempfile
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from pendant_launch import analysis as analyze  # noqa: E402

US = 1000  # ns
RATE = 500.0
PERIOD = 2_000 * US
N = 1000
# Hop durations of the attitude chain (ns): publish -> measurement -> estimate -> wrench -> first
# CAN frame -> last CAN frame; the MotorThrusts report follows the last frame by 20 us.
HOP = {"ingest": 100 * US, "estimator": 200 * US, "controller": 300 * US, "esc_output": 400 * US,
       "can": 50 * US}
E2E = sum(HOP.values())  # 1050 us
SLOW_EXTRA = 1_500 * US  # added to the controller hop of the slow samples: 2550 us > one period
LOST = {100, 101, 333, 700}
SLOW = {150, 151, 152, 500}
SHORT_CHAIN = {200, 600}  # answered by a command with only the sensor hop in its trace
T0 = 1_000_000_000


def write(path, header, rows):
    path.write_text(header + "\n" + "".join(",".join(str(v) for v in r) + "\n" for r in rows))


def make_trace(d, can=True):
    att, thr, frames = [], [], []
    for k in range(N):
        ts = T0 + k * PERIOD
        pub = ts + 10 * US
        att.append((k, k, ts, pub))
        t = pub
        stamps = []
        for name in ("ingest", "estimator", "controller", "esc_output", "can"):
            t += HOP[name] + (SLOW_EXTRA if name == "controller" and k in SLOW else 0)
            stamps.append(t)
        # esc_output's report: zero_reason 0, then the hop trace (attitude, measurement, estimate,
        # wrench publish times).
        trace = (4, pub, *stamps[:3]) if k not in SHORT_CHAIN else (1, pub, 0, 0, 0)
        if k in LOST:
            continue
        if can:
            frames.append((k % 32, stamps[3], stamps[4], 1))
            thr.append((len(thr), k, ts, stamps[4] + 20 * US, 0, *trace))
        else:
            thr.append((len(thr), k, ts, stamps[3], 0, *trace))
        if k % 5 == 0 and k > 0:  # (seq 0, t0) is both chains' first sample: before arming
            # The velocity sample taken at the same instant (same timestamp_sample, own seq j): its
            # command is fast and goes out first, with transfer id j % 32.
            j = k // 5
            vpub = pub
            vtrace = (4, vpub, vpub + 50 * US, vpub + 100 * US, vpub + 250 * US)
            if can:
                frames.append((j % 32, vpub + 300 * US, vpub + 350 * US, 1))
                thr.append((len(thr), j, ts, vpub + 370 * US, 0, *vtrace))
            else:
                thr.append((len(thr), j, ts, vpub + 300 * US, 0, *vtrace))
    frames.sort(key=lambda f: f[2])
    thr.sort(key=lambda r: r[3])
    hdr = "seq,source_seq,source_ts_ns,published_ns"
    write(d / "trace_attitude.csv", hdr, att)
    write(d / "trace_thrusts.csv", hdr + ",zero_reason,upstream_count,upstream_0_ns,upstream_1_ns,"
          "upstream_2_ns,upstream_3_ns", thr)
    write(d / "trace_can.csv", "transfer_id,first_rx_ns,last_rx_ns,nonzero", frames)
    (d / "trace_info.json").write_text(json.dumps({"can": can, "full": False}))


def expected_window():
    last_pub = T0 + (N - 1) * PERIOD + 10 * US
    return [k for k in range(N) if T0 + k * PERIOD + 10 * US <= last_pub - analyze.END_MARGIN_NS]


class AnalyzeTest(unittest.TestCase):
    def check(self, can):
        with tempfile.TemporaryDirectory() as tmp:
            d = Path(tmp)
            make_trace(d, can)
            fig, table = analyze.join(d, RATE)
        window = expected_window()
        lost = [k for k in window if k in LOST]
        slow = [k for k in window if k in SLOW]
        self.assertEqual(fig["samples"], len(window))
        self.assertEqual(fig["lost"], len(lost))
        self.assertEqual(fig["deadline_misses"], len(lost) + len(slow))
        e2e = (E2E if can else E2E - HOP["can"]) / 1e3
        by_seq = {r["seq"]: r for r in table}
        for k in window:
            if k in LOST:
                self.assertIsNone(by_seq[k]["e2e_us"], k)
                continue
            want = e2e + (SLOW_EXTRA / 1e3 if k in SLOW else 0.0)
            # Exact: a velocity command sharing the transfer id would give ~340 us here.
            self.assertAlmostEqual(by_seq[k]["e2e_us"], want, places=6, msg=f"sample {k}")
            if k in SHORT_CHAIN:
                self.assertNotIn("ingest", by_seq[k], k)
                continue
            self.assertAlmostEqual(by_seq[k]["ingest"], HOP["ingest"] / 1e3, places=6)
            self.assertAlmostEqual(by_seq[k]["esc_output"], HOP["esc_output"] / 1e3, places=6)
            hops = sum(by_seq[k][h] for h in analyze.HOPS if by_seq[k].get(h) is not None)
            self.assertAlmostEqual(hops, want, places=6, msg=f"hops of sample {k} add up")
        self.assertAlmostEqual(fig["p50_us"], e2e, places=1)
        self.assertAlmostEqual(fig["max_us"], e2e + SLOW_EXTRA / 1e3, places=1)
        self.assertAlmostEqual(fig["hops"]["estimator"]["p50_us"], HOP["estimator"] / 1e3, places=1)
        short = [k for k in window if k in SHORT_CHAIN]
        self.assertEqual(fig["hops"]["ingest"]["samples"], len(window) - len(lost) - len(short))
        self.assertEqual("can" in fig["hops"], can)
        if can:
            self.assertAlmostEqual(fig["hops"]["can"]["max_us"], HOP["can"] / 1e3, places=1)

    def test_percentile_is_linear_between_closest_ranks(self):
        # Hand-computed from the definition (Hyndman and Fan 7): rank = p / 100 * (n - 1).
        v = [40.0, 10.0, 30.0, 20.0]  # sorted 10 20 30 40, n = 4
        self.assertEqual(analyze.percentile(v, 0), 10.0)
        self.assertEqual(analyze.percentile(v, 100), 40.0)
        self.assertAlmostEqual(analyze.percentile(v, 50), 25.0)  # rank 1.5
        self.assertAlmostEqual(analyze.percentile(v, 90), 37.0)  # rank 2.7
        self.assertAlmostEqual(analyze.percentile(v, 99.9), 39.97)  # rank 2.997
        self.assertIsNone(analyze.percentile([], 50))
        self.assertEqual(analyze.percentiles([5.0])["p99_us"], 5.0)

    def test_can_end_point_with_colliding_transfer_ids(self):
        self.check(can=True)

    def test_dds_only_end_point(self):
        self.check(can=False)


if __name__ == "__main__":
    unittest.main()
