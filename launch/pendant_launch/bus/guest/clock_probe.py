#!/usr/bin/python3
"""Measures a user-mode-linux guest's CLOCK_REALTIME against the host's over the TAP link.

  clock_probe.py serve [--port P]                      in the guest: answer each datagram with
                                                       the guest's CLOCK_REALTIME and
                                                       CLOCK_MONOTONIC (ns, decimal)
  clock_probe.py query --host IP [--port P] [--count N] [--out FILE]
                                                       on the host: N probes 5 ms apart; prints
                                                       and writes the estimate as JSON

Why: on the guest bus (__init__.py) the CAN frames are stamped by the guest's kernel while the
events (SIGSTOP, the operator's disarm) are stamped on the host. UML starts its realtime clock from
the host's and advances it with the host's monotonic clock, so the two should agree to within
microseconds; this measures it instead of assuming it (it was -1.2 to -1.7 ms here). The guest's
CLOCK_MONOTONIC starts at its boot; its offset to the host's is measured the same way (esc_output's
reports are stamped with it). NTP-style: offset = guest time - midpoint of the host's send and
receive times, from the probe with the shortest round trip; the uncertainty is half that round
trip. Both guest clocks are read at one instant, so guest realtime - guest monotonic is exact.
"""
import argparse
import json
import socket
import sys
import time

DEFAULT_PORT = 7399


def serve(port):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("0.0.0.0", port))
    while True:
        data, peer = s.recvfrom(64)
        rt, mono = time.time_ns(), time.monotonic_ns()
        s.sendto(f"{rt} {mono} ".encode() + data[:32], peer)


def query(host, port, count, out):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.settimeout(0.5)
    best = None
    answered = 0
    for i in range(count):
        tag = str(i).encode()
        t1, m1 = time.time_ns(), time.monotonic_ns()
        s.sendto(tag, (host, port))
        try:
            while True:
                data, _ = s.recvfrom(96)
                t2, m2 = time.time_ns(), time.monotonic_ns()
                guest_rt, guest_mono, echoed = data.split(b" ", 2)
                if echoed == tag:  # not a late answer to an earlier probe
                    break
        except (socket.timeout, ValueError):
            continue
        answered += 1
        rtt = t2 - t1
        if best is None or rtt < best["rtt_ns"]:
            best = {"guest_minus_host_ns": int(guest_rt) - (t1 + t2) // 2,
                    "guest_mono_minus_host_mono_ns": int(guest_mono) - (m1 + m2) // 2,
                    "guest_realtime_minus_monotonic_ns": int(guest_rt) - int(guest_mono),
                    "rtt_ns": rtt}
        time.sleep(0.005)
    if best is None:
        print(f"clock_probe: no answer from {host}:{port} to {count} probes", file=sys.stderr)
        return 1
    best.update({"uncertainty_ns": best["rtt_ns"] // 2, "probes": count, "answered": answered,
                 "host": host, "measured_at_host_realtime_ns": time.time_ns()})
    text = json.dumps(best)
    print(text)
    if out:
        with open(out, "w") as f:
            f.write(text + "\n")
    return 0


def load(run_dir):
    """The probes the guest bus (__init__.py) left in run_dir (guest_clock_start.json before
    arming, guest_clock_end.json after the run), combined: each offset is the mean of the two, the
    guest's realtime - monotonic the start probe's, and each uncertainty the larger half round trip
    plus half the drift between the probes. None when the run had no guest of its own."""
    import os
    paths = [os.path.join(run_dir, f"guest_clock_{w}.json") for w in ("start", "end")]
    if not all(os.path.exists(p) for p in paths):
        return None
    probes = []
    for path in paths:
        with open(path) as f:
            probes.append(json.load(f))

    def mean_and_drift(key):
        a, b = probes[0][key], probes[1][key]
        return (a + b) // 2, abs(a - b) // 2

    rt, rt_drift = mean_and_drift("guest_minus_host_ns")
    mono, mono_drift = mean_and_drift("guest_mono_minus_host_mono_ns")
    half_rtt = max(p["uncertainty_ns"] for p in probes)
    return {"guest_minus_host_ns": rt, "realtime_uncertainty_ns": half_rtt + rt_drift,
            "guest_mono_minus_host_mono_ns": mono, "monotonic_uncertainty_ns": half_rtt + mono_drift,
            "guest_realtime_minus_monotonic_ns": probes[0]["guest_realtime_minus_monotonic_ns"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("serve")
    p.add_argument("--port", type=int, default=DEFAULT_PORT)
    p = sub.add_parser("query")
    p.add_argument("--host", required=True)
    p.add_argument("--port", type=int, default=DEFAULT_PORT)
    p.add_argument("--count", type=int, default=50)
    p.add_argument("--out", default=None)
    args = ap.parse_args()
    if args.command == "serve":
        serve(args.port)
        return 0
    return query(args.host, args.port, args.count, args.out)


if __name__ == "__main__":
    sys.exit(main())
