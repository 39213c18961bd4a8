#!/usr/bin/python3
"""Joins plant_sim's latency trace (trace_*.csv in a `deploy/stack run` output folder) into
per-sample end-to-end and per-hop latencies, and draws the histogram and time-series plots.

  tools/latency/analyze.py DIR [--rate HZ] [--json OUT]     (deploy/latency calls analyze())

How a sample is traced (all times CLOCK_MONOTONIC ns of the one host, no extra clocks):
  attitude sample k      trace_attitude.csv: seq k, timestamp_sample t_k, publish time
  MotorThrusts           trace_thrusts.csv: esc_output's report, published right after it sent the
                         CAN transfer (or, with --can none, right after allocation: the DDS-only end
                         point); it derives from attitude sample k when (source_seq, source_ts) ==
                         (k, t_k) (velocity samples have their own seq counter, so the pair, not the
                         seq alone, tells the two chains apart). Its header's in-band hop trace
                         (upstream_0..3_ns, idl/header.idl) holds the publish times of the attitude
                         sample, measurement, estimate and wrench command it answers.
  CAN transfer           trace_can.csv: transfer id (= source seq % 32), kernel receive time of the
                         first and last frame at plant_sim's socket
Every following MotorThrusts report (either chain) claims the last unclaimed CAN transfer with its
transfer id received before the report was published (esc_output sends, then reports, in one
thread), so a command derived from a velocity sample that shares the transfer id of a pending
attitude sample is never taken for it. A sample whose report is missing takes the first unclaimed
transfer with its id within 100 ms (end to end only: the hops rode on the lost report); none: lost.
(Attitude and velocity seq 0 come from the same first tick and cannot be told apart; that is long
before arming.)
Hops: ingest = measurement publish - attitude publish, estimator = estimate - measurement,
controller = wrench - estimate, esc_output = first CAN frame (DDS-only: MotorThrusts publish) -
wrench, can = last CAN frame - first CAN frame; they add up to the end-to-end latency. Where a
sample was lost is not in this trace (no message of it reached the end): bench/soak's per-hop
counters say that.
"""
import argparse
import bisect
import csv
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "canlog"))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "deploy" / "uml"))
import canlog  # noqa: E402
import clock_probe  # noqa: E402

HOPS = ("ingest", "estimator", "controller", "esc_output", "can")
END_MARGIN_NS = 200_000_000  # samples this close to plant_sim's stop may be in flight: not counted
MATCH_WINDOW_NS = 100_000_000  # a command later than this is not the answer to the sample
REPORT_SLACK_NS = 50_000  # kernel stamps are CLOCK_REALTIME converted to MONOTONIC: allow 50 us


def read_rows(path):
    if not path.exists():
        return None
    with open(path) as f:
        return [[int(v) for v in row] for row in list(csv.reader(f))[1:] if row]


def percentiles(values):
    """The issue's percentile set, in us (NaN-free; None when there is nothing)."""
    if len(values) == 0:
        return {k: None for k in ("p50_us", "p90_us", "p99_us", "p999_us", "max_us")}
    a = np.asarray(values, dtype=float)
    p = np.percentile(a, [50, 90, 99, 99.9])
    return {"p50_us": round(float(p[0]), 1), "p90_us": round(float(p[1]), 1),
            "p99_us": round(float(p[2]), 1), "p999_us": round(float(p[3]), 1),
            "max_us": round(float(a.max()), 1)}


CHAIN_DEPTH = 4  # upstream hops of a report of the stack's chain: attitude, measurement,
#                 estimate, wrench command (a command from elsewhere, e.g. an injector, has fewer)


ESC_OUTPUT_NODE = 10


def import_guest_bus(run_dir):
    """For a `deploy/stack run --esc-in-uml --candump` run (esc_output and the bus in a
    user-mode-linux guest, plant_sim natively without a bus): writes trace_can.csv from the guest's
    candump and moves esc_output's report times (trace_thrusts.csv, the guest's CLOCK_MONOTONIC)
    onto the host's CLOCK_MONOTONIC, with the offsets deploy/uml/clock_probe.py measured before and
    after the run. Both guest clocks are read at one instant, so CAN frames and reports keep their
    exact order; their offset to the host's times is known to +- the probe's half round trip.
    Returns what the import found (for latency.json)."""
    d = Path(run_dir)
    info = json.loads((d / "trace_info.json").read_text())
    if info.get("guest_bus_imported"):
        return info["guest_bus"]
    clocks = clock_probe.load(d)
    mono_offset = clocks["guest_mono_minus_host_mono_ns"]
    guest_rt_minus_mono = clocks["guest_realtime_minus_monotonic_ns"]
    transfers, errors = canlog.raw_commands(d / "candump.log", node=ESC_OUTPUT_NODE)

    def host_mono(guest_rt_ns):
        return guest_rt_ns - guest_rt_minus_mono - mono_offset

    with open(d / "trace_can.csv", "w") as f:
        f.write("transfer_id,first_rx_ns,last_rx_ns,nonzero\n")
        for t in transfers:
            f.write(f"{t.tid},{host_mono(t.t_first_ns)},{host_mono(t.t_ns)},{0 if t.zero else 1}\n")
    path = d / "trace_thrusts.csv"
    header, *lines = path.read_text().splitlines()
    with open(path, "w") as f:  # only the report's own publish time is the guest's clock
        f.write(header + "\n")
        for row in (list(map(int, line.split(","))) for line in lines if line):
            row[3] -= mono_offset
            f.write(",".join(map(str, row)) + "\n")
    found = {"raw_commands": len(transfers), "capture_errors": errors,
             "guest_mono_minus_host_mono_ns": mono_offset,
             "clock_uncertainty_us": clocks["monotonic_uncertainty_ns"] / 1e3}
    info.update({"can": True, "guest_bus_imported": True, "guest_bus": found})
    (d / "trace_info.json").write_text(json.dumps(info, indent=2))
    return found


def analyze(run_dir, rate_hz):
    """Returns (figures dict, per-sample table) for one run folder."""
    d = Path(run_dir)
    info = json.loads((d / "trace_info.json").read_text())
    attitude = read_rows(d / "trace_attitude.csv") or []
    attitude_ts = {r[0]: r[2] for r in attitude}
    attitude_pub = {r[0]: r[3] for r in attitude}
    thrusts = read_rows(d / "trace_thrusts.csv") or []
    # The following (non-zero-reason) reports that answer an attitude sample: sample -> publish ns,
    # and the publish times of its measurement, estimate and wrench command from the report's hop
    # trace (when the report came down the whole chain and its first hop is that sample's publish).
    report = {}
    upstream = {}
    for row in thrusts:
        seq, source_seq, source_ts, published, zero_reason = row[:5]
        count, up = (row[5], row[6:]) if len(row) > 5 else (0, [])  # a run from before the trace
        if zero_reason != 0 or attitude_ts.get(source_seq) != source_ts or source_seq in report:
            continue
        report[source_seq] = published
        if count == CHAIN_DEPTH and up[0] == attitude_pub[source_seq]:
            upstream[source_seq] = up[1:CHAIN_DEPTH]

    can = info.get("can", True)
    frame_of = {}  # (source_seq, source_ts) of a following report -> (last_rx, first_rx)
    free = {}  # transfer id -> frames no report claimed, by last_rx
    if can:
        by_tid = {}
        for tid, first_rx, last_rx, nonzero in read_rows(d / "trace_can.csv") or []:
            if nonzero:
                by_tid.setdefault(tid, []).append((last_rx, first_rx))
        for v in by_tid.values():
            v.sort()
        claimed = set()
        # Every following report (attitude or velocity chain) claims the last frame with its
        # transfer id received before it was published: esc_output sends, then reports.
        for seq, source_seq, source_ts, published, zero_reason, *_ in sorted(thrusts,
                                                                               key=lambda r: r[3]):
            if zero_reason != 0:
                continue
            frames = by_tid.get(source_seq % 32, [])
            i = bisect.bisect_right(frames, (published + REPORT_SLACK_NS, 1 << 62)) - 1
            while i >= 0 and frames[i] in claimed and frames[i][0] > published - MATCH_WINDOW_NS:
                i -= 1
            if i >= 0 and frames[i] not in claimed and frames[i][0] > published - MATCH_WINDOW_NS:
                claimed.add(frames[i])
                frame_of.setdefault((source_seq, source_ts), frames[i])
        free = {tid: [f for f in v if f not in claimed] for tid, v in by_tid.items()}

    # Samples counted: from the first one the armed stack answered to the end of plant_sim's
    # recording less a margin; before arming no command answers a sample by design.
    if not report or not attitude:
        return {"samples": 0, "lost": 0, "error": "no command answered any attitude sample"}, []
    first = min(report)
    last_pub = max(attitude_pub.values())
    window = [k for k in sorted(attitude_pub) if k >= first and
              attitude_pub[k] <= last_pub - END_MARGIN_NS]
    period_ns = 1e9 / rate_hz
    table = []
    for k in window:
        pub = attitude_pub[k]
        row = {"seq": k, "t_ns": pub, "e2e_us": None}
        end = first_frame = None
        if can:
            pick = frame_of.get((k, attitude_ts[k]))
            if pick is None:
                # Its report was lost (or never came): the first unclaimed frame with its transfer
                # id within the match window, if any; otherwise the command never came.
                frames = free.get(k % 32, [])
                i = bisect.bisect_right(frames, (pub, 1 << 62))
                if i < len(frames) and frames[i][0] <= pub + MATCH_WINDOW_NS:
                    pick = frames.pop(i)
            if pick is not None:
                end, first_frame = pick
        else:
            end = report.get(k)
        if end is not None:
            row["e2e_us"] = (end - pub) / 1e3
            if k in upstream:
                stamps = [pub, *upstream[k], first_frame if can else end]
                for i, name in enumerate(HOPS[:4]):
                    row[name] = (stamps[i + 1] - stamps[i]) / 1e3
            row["can"] = (end - first_frame) / 1e3 if can else None
        table.append(row)

    e2e = [r["e2e_us"] for r in table if r["e2e_us"] is not None]
    lost = sum(1 for r in table if r["e2e_us"] is None)
    misses = lost + sum(1 for v in e2e if v * 1e3 > period_ns)
    figures = {"samples": len(table), "lost": lost, **percentiles(e2e),
               "deadline_misses": misses, "deadline_us": round(period_ns / 1e3, 1)}
    hops = {}
    for name in HOPS:
        if name == "can" and not can:
            continue
        vals = [r[name] for r in table if r.get(name) is not None]
        hops[name] = {"samples": len(vals), **percentiles(vals)}
    figures["hops"] = hops
    figures["trace_full"] = info.get("full", False)
    return figures, table


def plot(out_dir, table, figures, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    e2e = np.array([r["e2e_us"] for r in table if r["e2e_us"] is not None]) / 1e3
    fig, ax = plt.subplots(figsize=(8, 4.5))
    if len(e2e):
        bins = np.linspace(0, max(e2e.max(), figures["deadline_us"] / 1e3) * 1.02, 120)
        ax.hist(e2e, bins=bins, log=True, histtype="stepfilled", alpha=0.35, label="end to end")
        for name in figures.get("hops", {}):
            v = np.array([r[name] for r in table if r.get(name) is not None]) / 1e3
            if len(v):
                ax.hist(v, bins=bins, log=True, histtype="step", lw=1.1, label=name)
    ax.axvline(figures["deadline_us"] / 1e3, color="red", ls="--", lw=1, label="one period")
    ax.set_xlabel("latency [ms]")
    ax.set_ylabel("samples")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "latency_histogram.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4.5))
    if table:
        t0 = table[0]["t_ns"]
        t = np.array([(r["t_ns"] - t0) / 1e9 for r in table if r["e2e_us"] is not None])
        ax.plot(t, e2e, ".", ms=1.5, label="end to end")
        lost_t = [(r["t_ns"] - t0) / 1e9 for r in table if r["e2e_us"] is None]
        if lost_t:
            top = e2e.max() if len(e2e) else 1.0
            ax.plot(lost_t, [top] * len(lost_t), "rx", ms=4, label=f"lost ({len(lost_t)})")
    ax.axhline(figures["deadline_us"] / 1e3, color="red", ls="--", lw=1, label="one period")
    ax.set_xlabel("sample publish time since the first counted sample [s]")
    ax.set_ylabel("latency [ms]")
    ax.set_yscale("log")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "latency_timeseries.png", dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--rate", type=float, default=500.0)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    figures, table = analyze(args.dir, args.rate)
    text = json.dumps(figures, indent=2)
    if args.json:
        Path(args.json).write_text(text + "\n")
    print(text)
    return 0 if figures.get("samples") else 1


if __name__ == "__main__":
    sys.exit(main())
