"""Reads `candump -L` logs and reassembles DroneCAN RawCommand transfers, written from the DroneCAN
specification (not from the project's codec, so the tests check the codec too):

  29-bit id (message frame): priority [28:24] | data type id [23:8] | service flag [7] = 0 | source
  node [6:0]. uavcan.equipment.esc.RawCommand is data type id 1030.
  Last data byte of every frame is the tail byte: start [7] | end [6] | toggle [5] | transfer id
  [4:0]. A multi-frame transfer begins with a 2-byte transfer CRC, toggle starts at 0 and alternates.
  RawCommand's payload is int14[<=20] (tail array: no length), so 6 rotors are 84 bits = 11 bytes;
  an all-zero command is an all-zero payload.

Times are candump's kernel receive timestamps, CLOCK_REALTIME seconds (as float ns here).
"""
import re

RAW_COMMAND_DTID = 1030
LINE = re.compile(r"^\((\d+)\.(\d+)\)\s+(\S+)\s+([0-9A-Fa-f]+)#([0-9A-Fa-f]*)")


class Transfer:
    """t_ns: receive time of the transfer's last frame; t_first_ns: of its first."""
    __slots__ = ("t_ns", "node", "tid", "payload", "frames", "t_first_ns")

    def __init__(self, t_ns, node, tid, payload, frames, t_first_ns=None):
        self.t_ns, self.node, self.tid, self.payload, self.frames = t_ns, node, tid, payload, frames
        self.t_first_ns = t_ns if t_first_ns is None else t_first_ns

    @property
    def zero(self):
        return not any(self.payload)

    @property
    def rotors(self):
        return len(self.payload) * 8 // 14


def frames(path):
    """Yields (t_ns, can_id, data bytes) for every extended frame of the log."""
    with open(path) as f:
        for line in f:
            m = LINE.match(line.strip())
            if not m:
                continue
            sec, frac, _iface, ident, data = m.groups()
            if len(ident) != 8:  # standard 11-bit frame: not DroneCAN
                continue
            t_ns = int(sec) * 1_000_000_000 + int(frac.ljust(9, "0")[:9])
            yield t_ns, int(ident, 16), bytes.fromhex(data)


def raw_commands(path, node=10):
    """Complete RawCommand transfers from `node`, in bus order. Returns (transfers, errors)."""
    transfers, errors = [], 0
    partial = None  # (t_first, tid, toggle, payload bytes, frames)
    for t_ns, ident, data in frames(path):
        if (ident >> 8) & 0xFFFF != RAW_COMMAND_DTID or ident & 0x80 or ident & 0x7F != node:
            continue
        if not data:
            errors += 1
            continue
        tail = data[-1]
        start, end, toggle, tid = bool(tail & 0x80), bool(tail & 0x40), bool(tail & 0x20), tail & 0x1F
        body = data[:-1]
        if start and end:
            if toggle:
                errors += 1
                continue
            transfers.append(Transfer(t_ns, node, tid, body, 1))
            partial = None
            continue
        if start:
            if toggle:
                errors += 1
                partial = None
                continue
            partial = [t_ns, tid, False, bytearray(body), 1]
            continue
        if partial is None or partial[1] != tid or toggle == partial[2]:
            errors += 1
            partial = None
            continue
        partial[2] = toggle
        partial[3] += body
        partial[4] += 1
        if end:
            payload = bytes(partial[3][2:])  # drop the transfer CRC
            transfers.append(Transfer(t_ns, node, tid, payload, partial[4], partial[0]))
            partial = None
    return transfers, errors


def first(transfers, after_ns, pred):
    for t in transfers:
        if t.t_ns >= after_ns and pred(t):
            return t
    return None


def between(transfers, lo_ns, hi_ns):
    return [t for t in transfers if lo_ns <= t.t_ns < hi_ns]


def longest_gap_ns(transfers, lo_ns, hi_ns, pred=lambda t: True):
    """Longest time between consecutive transfers satisfying pred in [lo, hi) (with the bounds)."""
    times = [lo_ns] + [t.t_ns for t in transfers if lo_ns <= t.t_ns < hi_ns and pred(t)] + [hi_ns]
    return max(b - a for a, b in zip(times, times[1:]))


def longest_run_ns(transfers, lo_ns, hi_ns, pred):
    """Longest stretch in [lo, hi) during which pred held for every transfer: from the first
    transfer of a run to the next transfer not satisfying pred (or hi). 0 without such a transfer."""
    longest, start = 0, None
    for t in transfers:
        if not lo_ns <= t.t_ns < hi_ns:
            continue
        if pred(t):
            start = t.t_ns if start is None else start
        elif start is not None:
            longest, start = max(longest, t.t_ns - start), None
    if start is not None:
        longest = max(longest, hi_ns - start)
    return longest


class Capture:
    """candump -L vcan0 into `path`, spooled to a private file in /tmp first and copied to `path`
    when stopped (a write per frame to a slow or shared file system costs the capture frames)."""

    def __init__(self, path):
        import os
        import subprocess
        import tempfile
        self.path = path
        fd, self.spool = tempfile.mkstemp(prefix="candump.", dir="/tmp")
        os.close(fd)
        self.proc = subprocess.Popen(["candump", "-L", "-r", "8388608", "vcan0"],
                                     stdout=open(self.spool, "w"), stderr=subprocess.DEVNULL)

    def stop(self):
        import shutil
        import signal
        self.proc.send_signal(signal.SIGINT)
        self.proc.wait(timeout=10)
        shutil.copyfile(self.spool, self.path)


def shifted(transfers, by_ns):
    """The transfers with every time moved by by_ns."""
    return [Transfer(t.t_ns + by_ns, t.node, t.tid, t.payload, t.frames, t.t_first_ns + by_ns)
            for t in transfers]
