#!/usr/bin/python3
"""Unit test of tools/latency/analyze.py on a synthetic trace whose latencies are known by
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

sys.path.insert(0, str(Path(__file__).resolve().parent))
import analyze  # noqa: E402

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
            fig, table = analyze.analyze(d, RATE)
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

    def test_guest_bus_import(self):
        """A --esc-in-uml run: the CAN frames come from candump in a guest (its CLOCK_REALTIME, us
        resolution) and esc_output's reports carry the guest's CLOCK_MONOTONIC. After the import
        the analysis must give exactly the figures of the same trace taken on the host."""
        mono_off = 5_000_000_000_000 * US - 123_000  # guest monotonic - host monotonic (ns)
        rt_minus_mono = 1_797_000_000_000_000_000   # the guest's realtime - monotonic (ns)
        with tempfile.TemporaryDirectory() as tmp:
            d = Path(tmp)
            make_trace(d, can=True)
            want, _ = analyze.analyze(d, RATE)
            frames = [[int(v) for v in line.split(",")]
                      for line in (d / "trace_can.csv").read_text().splitlines()[1:]]
            # DroneCAN RawCommand (data type 1030) from node 10, 6 rotors = 11 payload bytes: a
            # 2-byte transfer CRC + 5 bytes + tail, then 6 bytes + tail (start/end/toggle/tid).
            ident = f"{(16 << 24) | (1030 << 8) | 10:08X}"
            payload = bytes(range(1, 12))
            lines = []
            for tid, first, last, _ in frames:
                for t, data in ((first, b"\0\0" + payload[:5] + bytes([0x80 | tid])),
                                (last, payload[5:] + bytes([0x40 | 0x20 | tid]))):
                    g = t + mono_off + rt_minus_mono  # the guest's realtime of that host instant
                    lines.append((g, f"({g // 10**9}.{g % 10**9 // 1000:06d}) vcan0 "
                                     f"{ident}#{data.hex().upper()}"))
            (d / "candump.log").write_text("".join(t[1] + "\n" for t in sorted(lines)))
            (d / "trace_can.csv").write_text("transfer_id,first_rx_ns,last_rx_ns,nonzero\n")
            thr = (d / "trace_thrusts.csv").read_text().splitlines()
            moved = [thr[0]] + [",".join(f[:3] + [str(int(f[3]) + mono_off)] + f[4:])
                                for f in (line.split(",") for line in thr[1:])]
            (d / "trace_thrusts.csv").write_text("\n".join(moved) + "\n")
            info = json.loads((d / "trace_info.json").read_text())
            (d / "trace_info.json").write_text(json.dumps(dict(info, can=False)))
            for w in ("start", "end"):
                (d / f"guest_clock_{w}.json").write_text(json.dumps({
                    "guest_minus_host_ns": 0, "guest_mono_minus_host_mono_ns": mono_off,
                    "guest_realtime_minus_monotonic_ns": rt_minus_mono, "uncertainty_ns": 80_000}))
            found = analyze.import_guest_bus(d)
            self.assertEqual(found["raw_commands"], len(frames))
            self.assertEqual(found["capture_errors"], 0)
            self.assertAlmostEqual(found["clock_uncertainty_us"], 80.0)
            got, _ = analyze.analyze(d, RATE)
        for key in ("samples", "lost", "deadline_misses", "p50_us", "p99_us", "max_us"):
            self.assertEqual(got[key], want[key], key)
        self.assertEqual(got["hops"], want["hops"])

    def test_can_end_point_with_colliding_transfer_ids(self):
        self.check(can=True)

    def test_dds_only_end_point(self):
        self.check(can=False)


if __name__ == "__main__":
    unittest.main()
