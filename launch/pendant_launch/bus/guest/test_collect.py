#!/usr/bin/python3
"""Unit tests of the guest bus: its link addressing per DDS domain, and collect(): a trace taken
on the host, re-expressed as the guest would leave it (candump frames with the guest's
CLOCK_REALTIME, esc_output's reports on the guest's CLOCK_MONOTONIC, the clock probes), must give
exactly the host trace's figures after collect()."""
import json
import sys
import tempfile
import unittest
from pathlib import Path

LAUNCH = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(LAUNCH))
sys.path.insert(0, str(LAUNCH / "tests"))
from pendant_launch import analysis as analyze  # noqa: E402
from pendant_launch.bus.guest import GuestBus  # noqa: E402
from test_analysis import RATE, US, make_trace  # noqa: E402


class LinkTest(unittest.TestCase):
    def test_one_link_per_domain_and_both_sides_bound(self):
        g = GuestBus(160)  # 160 % 250 + 1
        self.assertEqual((g.device, g.host_ip, g.guest_ip),
                         ("pendant-tap161", "10.231.161.1", "10.231.161.2"))
        self.assertEqual(GuestBus(249).index, 250)
        self.assertEqual(GuestBus(250).index, 1)
        env = g.host_env()
        self.assertIn('<NetworkInterface address="10.231.161.1"/>', env["CYCLONEDDS_URI"])
        self.assertEqual((env["PENDANT_FASTDDS_INTERFACE"], env["PENDANT_FASTDDS_TRANSPORT"]),
                         ("10.231.161.1", "udp"))
        self.assertEqual((g.iface, g.plant_iface(), g.has_can), ("vcan0", "none", True))


class CollectTest(unittest.TestCase):
    def test_guest_bus_import(self):
        """A guest-bus run: the CAN frames come from candump in a guest (its CLOCK_REALTIME, us
        resolution) and esc_output's reports carry the guest's CLOCK_MONOTONIC. After the import
        the analysis must give exactly the figures of the same trace taken on the host."""
        mono_off = 5_000_000_000_000 * US - 123_000  # guest monotonic - host monotonic (ns)
        rt_minus_mono = 1_797_000_000_000_000_000   # the guest's realtime - monotonic (ns)
        with tempfile.TemporaryDirectory() as tmp:
            d = Path(tmp)
            make_trace(d, can=True)
            want, _ = analyze.join(d, RATE)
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
            found = GuestBus(0).collect(d)
            self.assertEqual(found["raw_commands"], len(frames))
            self.assertEqual(found["capture_errors"], 0)
            self.assertAlmostEqual(found["clock_uncertainty_us"], 80.0)
            got, _ = analyze.join(d, RATE)
        for key in ("samples", "lost", "deadline_misses", "p50_us", "p99_us", "max_us"):
            self.assertEqual(got[key], want[key], key)
        self.assertEqual(got["hops"], want["hops"])



if __name__ == "__main__":
    unittest.main()
