#!/usr/bin/env python3
"""Decay of the second pendulum mode in a run's timeseries.csv (pendant-offline or plant_sim: columns
t_s, q1..q5): the amplitude envelope of q4 and q5 at the mode's frequency after the run settled,
and its time constant.

    mode_decay.py RUN/timeseries.csv [--freq-hz 4.86] [--after S] [--json OUT]

Envelope: complex demodulation at the mode's frequency, q_i(t) e^{-j 2 pi f t} averaged over a
moving window of whole periods (about 1 s), |.| * 2, max over q4 and q5 (rad). From `--after` (the
settling time, default: the first time after which every |q_i| < 0.01 rad) the time constant is
the time the envelope takes to fall from its value A0 there to floor + (A0 - floor) / e, with
floor = the median envelope of the last quarter of the run (what noise keeps excited; 0 without
noise). If the envelope is already within 0.2 mrad of the floor at `--after`, there is no transient
left to time: the time constant is reported as 0 with the floor. stdlib only.
"""
import argparse
import cmath
import csv
import json
import math
import statistics
import sys


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    t = [float(r["t_s"]) for r in rows]
    q = [[float(r[f"q{i}"]) for r in rows] for i in range(1, 6)]
    return t, q


def settling(t, q, threshold=0.01):
    last_out = None
    for k in range(len(t)):
        if any(abs(q[i][k]) >= threshold for i in range(5)):
            last_out = k
    if last_out is None:
        return t[0]
    return t[last_out + 1] if last_out + 1 < len(t) else None


def envelope(t, x, freq):
    dt = (t[-1] - t[0]) / (len(t) - 1)
    n = max(1, round(round(1.0 * freq) / freq / dt))  # whole periods, about 1 s
    w = 2 * math.pi * freq
    z = [x[k] * cmath.exp(-1j * w * t[k]) for k in range(len(t))]
    # The slow first mode (0.41 Hz) and offsets demodulate to terms rotating at >= 4 Hz, which the
    # 1 s average of whole periods of the mode removes to first order.
    out = [0.0] * len(t)
    acc = 0j
    for k in range(len(t)):
        acc += z[k]
        if k >= n:
            acc -= z[k - n]
        if k >= n - 1:
            out[k - n // 2] = 2 * abs(acc / n)
    return out, n


def analyse(path, freq=4.86, after=None):
    t, q = load(path)
    if after is None:
        after = settling(t, q)
    if after is None:
        return {"file": path, "settled": False, "time_constant_s": None,
                "why": "never settled (every |q_i| < 0.01 rad to the end)"}
    e4, n = envelope(t, q[3], freq)
    e5, _ = envelope(t, q[4], freq)
    env = [max(a, b) for a, b in zip(e4, e5)]
    valid = range(n, len(t) - n)
    idx = [k for k in valid if t[k] >= after]
    if len(idx) < 10:
        return {"file": path, "settled": True, "time_constant_s": None, "why": "run too short"}
    tail = [env[k] for k in idx[len(idx) * 3 // 4:]]
    floor = statistics.median(tail)
    a0 = env[idx[0]]
    res = {"file": path, "settled": True, "after_s": after, "freq_hz": freq,
           "amplitude_at_after_rad": a0, "floor_rad": floor, "duration_s": t[-1] - t[0]}
    if a0 - floor < 2e-4:
        res["time_constant_s"] = 0.0
        res["why"] = "already within 0.2 mrad of the floor at the settling time"
        return res
    target = floor + (a0 - floor) / math.e
    for k in idx:
        if env[k] <= target:
            res["time_constant_s"] = t[k] - after
            return res
    res["time_constant_s"] = None
    res["why"] = (f"the envelope never fell to floor + (A0 - floor)/e = {target:.5f} rad "
                  f"within {t[idx[-1]] - after:.1f} s")
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--freq-hz", type=float, default=4.86)
    ap.add_argument("--after", type=float, default=None)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    res = analyse(args.csv, args.freq_hz, args.after)
    print(json.dumps(res, indent=2))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
