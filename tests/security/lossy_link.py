#!/usr/bin/env python3
"""A network link with delay and loss, in user space, between two interfaces of one namespace.

  lossy_link.py IF_A IF_B [--delay-ms 50] [--loss 0.10] [--mode clean|impaired|cut] [--seed N]
                [--stats FILE]

This kernel has no netem (CONFIG_NET_SCH_NETEM unset, no modules: `modprobe sch_netem` fails) and
no other qdisc that delays (tbf/htb only queue behind a rate). So the "cable" between the vehicle's
and the ground's namespace is this program: every Ethernet frame that arrives on one interface
(AF_PACKET, all protocols: ARP, multicast discovery, unicast data) is sent out of the other, in
mode `impaired` after --delay-ms and with probability --loss dropped, each direction on its own
(a constant delay keeps the order, as netem's delay without jitter does). On a kernel with netem the
same link is `tc qdisc add dev IF root netem delay 50ms loss 10%` on each end.

Modes switch at run time: SIGUSR1 impaired, SIGHUP clean, SIGUSR2 cut (every frame dropped: the
radio link lost). SIGTERM ends it and writes the counters (JSON) to --stats.
"""
import argparse
import heapq
import json
import random
import select
import signal
import socket
import sys
import time

ETH_P_ALL = 0x0003


def clear_udp_checksum(frame):
    """A veth hands a packet socket its frames before the checksum is filled in (transmit checksum
    offload: the field holds only the pseudo-header's partial sum), and the far side's kernel would
    drop them as corrupt. For IPv4 UDP a zero checksum means "none": set it, as a NIC would have
    filled in the real one. Only first fragments carry the UDP header."""
    if len(frame) < 34 or frame[12:14] != b"\x08\x00" or frame[23] != 17:
        return frame
    ihl = (frame[14] & 0x0F) * 4
    if int.from_bytes(frame[20:22], "big") & 0x1FFF:  # fragment offset: no UDP header here
        return frame
    at = 14 + ihl + 6
    if len(frame) < at + 2:
        return frame
    return frame[:at] + b"\x00\x00" + frame[at + 2:]


def open_interface(name):
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
    s.bind((name, 0))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 8 << 20)
    s.setblocking(False)
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--delay-ms", type=float, default=50.0)
    ap.add_argument("--loss", type=float, default=0.10)
    ap.add_argument("--mode", default="clean", choices=["clean", "impaired", "cut"])
    ap.add_argument("--seed", type=int, default=20)
    ap.add_argument("--stats", default=None)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    delay_s = args.delay_ms / 1000.0
    state = {"mode": args.mode, "stop": False}
    signal.signal(signal.SIGUSR1, lambda *_: state.__setitem__("mode", "impaired"))
    signal.signal(signal.SIGHUP, lambda *_: state.__setitem__("mode", "clean"))
    signal.signal(signal.SIGUSR2, lambda *_: state.__setitem__("mode", "cut"))
    signal.signal(signal.SIGTERM, lambda *_: state.__setitem__("stop", True))
    signal.signal(signal.SIGINT, lambda *_: state.__setitem__("stop", True))
    sa, sb = open_interface(args.a), open_interface(args.b)
    other = {sa: sb, sb: sa}
    name = {sa: f"{args.a}->{args.b}", sb: f"{args.b}->{args.a}"}
    stats = {n: {"forwarded": 0, "dropped": 0} for n in name.values()}
    queue = []  # (due monotonic s, sequence, out socket, frame, direction)
    seq = 0
    print(f"lossy_link: {args.a} <-> {args.b}, mode {state['mode']}", flush=True)
    while not state["stop"]:
        timeout = 0.2 if not queue else max(0.0, queue[0][0] - time.monotonic())
        try:
            ready, _, _ = select.select([sa, sb], [], [], timeout)
        except InterruptedError:
            ready = []
        for s in ready:
            d = name[s]
            while True:
                try:
                    frame, addr = s.recvfrom(65536)
                except (BlockingIOError, InterruptedError):
                    break
                if addr[2] == socket.PACKET_OUTGOING:  # our own sends on this interface
                    continue
                frame = clear_udp_checksum(frame)
                mode = state["mode"]
                if mode == "cut" or (mode == "impaired" and rng.random() < args.loss):
                    stats[d]["dropped"] += 1
                    continue
                if mode == "impaired":
                    seq += 1
                    heapq.heappush(queue, (time.monotonic() + delay_s, seq, other[s], frame, d))
                    continue
                try:
                    other[s].send(frame)
                    stats[d]["forwarded"] += 1
                except OSError:
                    stats[d]["dropped"] += 1
        now = time.monotonic()
        while queue and queue[0][0] <= now:
            _, _, out, frame, d = heapq.heappop(queue)
            try:
                out.send(frame)
                stats[d]["forwarded"] += 1
            except OSError:
                stats[d]["dropped"] += 1
    if args.stats:
        with open(args.stats, "w") as f:
            json.dump(stats, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
