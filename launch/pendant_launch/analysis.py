"""The one analysis of a run folder: summary.json, latency.csv and latency.json, and the plots,
for every bus. plant_sim records raw traces and its own metrics (plant.json, timeseries.csv,
trace_*.csv); the launcher's stack.json and the health snapshot services.json join them here.
Nothing else writes these files, and nothing rewrites them afterwards.

  python3 -m pendant_launch.analysis DIR [--rate HZ]      (`pendant sim` and `latency` call it)

Percentiles (every figure here, and the C++ benchmarks align to it): linear interpolation between
the closest ranks, numpy's default ("linear", Hyndman and Fan's definition 7): for n sorted values
v[0..n-1] and p in [0, 100], rank r = p / 100 * (n - 1), p-th = v[floor r] + (r - floor r) *
(v[floor r + 1] - v[floor r]). p0 is the minimum, p100 the maximum.

The latency join (end to end and per hop). How a sample is traced (all times CLOCK_MONOTONIC ns of the one host, no extra clocks):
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
A bus provider whose bus lives elsewhere (bus/) has brought its frames into trace_can.csv on this
host's clock before the analysis runs.
"""
import argparse
import bisect
import csv
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "idl" / "gen"))
from pendant_idlgen import wire_enums  # noqa: E402  the traces hold MotorThrusts.zero_reason's wire value

ZERO_NONE = wire_enums()["ZeroReason"]["ZERO_NONE"]

HOPS = ("ingest", "estimator", "controller", "esc_output", "can")
END_MARGIN_NS = 200_000_000  # samples this close to plant_sim's stop may be in flight: not counted
MATCH_WINDOW_NS = 100_000_000  # a command later than this is not the answer to the sample
REPORT_SLACK_NS = 50_000  # kernel stamps are CLOCK_REALTIME converted to MONOTONIC: allow 50 us
CHAIN_DEPTH = 4  # upstream hops of a report of the stack's chain: attitude, measurement,
#                 estimate, wrench command (a command from elsewhere, e.g. an injector, has fewer)
POINTS = (("p50_us", 50.0), ("p90_us", 90.0), ("p99_us", 99.0), ("p999_us", 99.9))


def percentile(values, p):
    """The p-th percentile (0..100) by linear interpolation between closest ranks (module doc);
    None for no values."""
    v = sorted(values)
    if not v:
        return None
    r = p / 100.0 * (len(v) - 1)
    lo = math.floor(r)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (r - lo) * (v[hi] - v[lo])


def percentiles(values):
    """p50, p90, p99, p99.9 and max in us, rounded to 0.1 us (None when there is nothing)."""
    out = {k: (None if not values else round(percentile(values, p), 1)) for k, p in POINTS}
    out["max_us"] = round(max(values), 1) if values else None
    return out


def read_rows(path):
    if not path.exists():
        return None
    with open(path) as f:
        return [[int(v) for v in row] for row in list(csv.reader(f))[1:] if row]


def join(run_dir, rate_hz):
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
        if zero_reason != ZERO_NONE or attitude_ts.get(source_seq) != source_ts or source_seq in report:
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
            if zero_reason != ZERO_NONE:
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


def plot_latency(out_dir, table, figures, title):
    plt = pyplot()
    out = Path(out_dir)
    e2e = [r["e2e_us"] / 1e3 for r in table if r["e2e_us"] is not None]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    if e2e:
        top = max(max(e2e), figures["deadline_us"] / 1e3) * 1.02
        bins = [top * i / 119 for i in range(120)]
        ax.hist(e2e, bins=bins, log=True, histtype="stepfilled", alpha=0.35, label="end to end")
        for name in figures.get("hops", {}):
            v = [r[name] / 1e3 for r in table if r.get(name) is not None]
            if v:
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
        t = [(r["t_ns"] - t0) / 1e9 for r in table if r["e2e_us"] is not None]
        ax.plot(t, e2e, ".", ms=1.5, label="end to end")
        lost_t = [(r["t_ns"] - t0) / 1e9 for r in table if r["e2e_us"] is None]
        if lost_t:
            top = max(e2e) if e2e else 1.0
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


def pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def load_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]} if rows else {}


def read_json(path, default=None):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return default


def plot_run(out, ts, summary, e2e_us):
    """joint_angles.png, wrench_thrusts.png and latency.png (when there are figures)."""
    plt = pyplot()
    swaps = [s["t_s"] for s in summary.get("controller_swaps", [])]
    t = ts["t_s"]
    fig, axes = plt.subplots(5, 1, sharex=True, figsize=(8, 9))
    for i, ax in enumerate(axes):
        ax.plot(t, ts[f"q{i + 1}"], lw=0.9)
        ax.axhspan(-0.01, 0.01, color="green", alpha=0.1)
        for s in swaps:
            ax.axvline(s, color="red", ls="--", lw=0.8)
        ax.set_ylabel(f"q{i + 1} [rad]")
        ax.grid(True, alpha=0.3)
    axes[0].set_title(f"Joint angles (true state), {summary['platform'].upper()} / "
                      f"{summary['controller']}" + (" -> swap (red)" if swaps else "")
                      + "; green: |q| < 0.01 rad")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(out / "joint_angles.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for k, name in zip(["fx", "fy", "fz", "mx", "my", "mz"], ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]):
        if any(abs(v) > 1e-12 for v in ts[k]):
            axes[0].plot(t, ts[k], lw=0.8, label=name)
    axes[0].set_ylabel("applied wrench [N, N m]")
    axes[0].legend(fontsize=8, ncol=6)
    for k in (k for k in ts if k.startswith("thrust")):
        axes[1].plot(t, ts[k], lw=0.8, label=k.replace("_n", ""))
    axes[1].set_ylabel("rotor thrust [N]")
    axes[1].set_xlabel("t [s]")
    axes[1].legend(fontsize=7, ncol=4)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        for s in swaps:
            ax.axvline(s, color="red", ls="--", lw=0.8)
    fig.tight_layout()
    fig.savefig(out / "wrench_thrusts.png", dpi=110)
    plt.close(fig)

    if e2e_us:
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.hist([v / 1000.0 for v in e2e_us], bins=100, log=True)
        ax.set_xlabel(f"sensor sample -> {summary['latency']['end']} [ms]")
        ax.set_ylabel("samples")
        ax.set_title("End-to-end latency (" + summary["latency"]["end"] + ")", fontsize=9)
        fig.tight_layout()
        fig.savefig(out / "latency.png", dpi=110)
        plt.close(fig)


def end_point(can):
    return ("the kernel receive time of the last CAN frame of its RawCommand" if can else
            "esc_output's MotorThrusts publish (no CAN hop)")


def latency(run_dir, rate_hz):
    """(figures, table) of the join, with the end point named ({} when there is no trace)."""
    d = Path(run_dir)
    if not (d / "trace_info.json").exists():
        return {"samples": 0, "error": "no trace (plant_sim did not run with --out)"}, []
    figures, table = join(d, rate_hz)
    can = read_json(d / "trace_info.json", {}).get("can", True)
    figures["end"] = "CAN frame" if can else "MotorThrusts publish"
    figures["definition"] = "attitude sample publish -> " + end_point(can)
    bus = read_json(d / "trace_info.json", {}).get("bus")
    if bus:
        figures["bus_side"] = bus
    return figures, table


def summarize(run_dir, rate_hz=None, plots=True):
    """Writes DIR/summary.json (plant.json + latency + stack.json + services.json) and
    DIR/latency.csv, and the plots. Returns the summary (None when plant_sim left nothing)."""
    d = Path(run_dir)
    plant = read_json(d / "plant.json")
    if plant is None:
        return None
    rate = rate_hz or plant.get("orientation_rate_hz", 500.0)
    figures, table = latency(d, rate)
    summary = dict(plant)
    summary["latency"] = {k: figures.get(k) for k in ("definition", "end", "samples", "lost",
                                                      "p50_us", "p90_us", "p99_us", "max_us")}
    summary.update(read_json(d / "stack.json", {}))
    summary.update(read_json(d / "services.json", {}) or {})
    (d / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    rows = [(r["seq"], r["e2e_us"]) for r in table if r["e2e_us"] is not None]
    (d / "latency.csv").write_text("sample_seq,latency_us\n"
                                   + "".join(f"{k},{v:.1f}\n" for k, v in rows))
    if plots and (d / "timeseries.csv").exists():
        ts = load_csv(d / "timeseries.csv")
        if ts:
            plot_run(d, ts, summary, [v for _, v in rows])
    return summary


def report(d, summary):
    """The main job's printed report."""
    p = print
    p(f"[report] {summary['platform']} / {summary['controller']}, {summary['duration_s']:.1f} s "
      f"simulated, bus {summary.get('can', '?')}, DDS {summary.get('dds', '?')}")
    if summary.get("thrusts_from"):
        p(f"[report] plant_sim applies the thrusts of {summary['thrusts_from']}")
    settle = summary.get("settling_time_s")
    p("[report] NOT damped: some |q_i| >= 0.01 rad at the end of the run" if settle is None else
      f"[report] damped: every |q_i| < 0.01 rad from t = {settle:.2f} s on")
    for s in summary.get("controller_swaps", []):
        p(f"[report] controller swap at t = {s['t_s']:.2f} s: {s['from']} -> {s['to']}")
    for e in summary.get("events", []):
        p(f"[report] event at t = {e['t_s']:.2f} s after arming: {e['action']}")
    lat = summary.get("latency", {})
    if lat.get("samples"):
        p(f"[report] latency sensor sample -> {lat['end']}: p50 {lat['p50_us'] / 1000:.2f} ms, "
          f"p90 {lat['p90_us'] / 1000:.2f} ms, p99 {lat['p99_us'] / 1000:.2f} ms, "
          f"max {lat['max_us'] / 1000:.2f} ms over {lat['samples']} samples ({lat['lost']} lost)")
    p(f"[report] E-hat {summary['energy_hat']:.2f}, peak thrust {summary['peak_thrust_n']:.2f} N, "
      f"restarts {summary.get('restarts', {})}")
    p(f"[report] report: {d / 'summary.json'}; plots: {d / 'joint_angles.png'}, "
      f"{d / 'wrench_thrusts.png'}, {d / 'latency.png'}; logs: {d / 'logs'}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--rate", type=float, default=None)
    args = ap.parse_args(argv)
    summary = summarize(args.dir, args.rate)
    if summary is None:
        print(f"[report] no complete run in {args.dir} (no plant.json)", file=sys.stderr)
        return 1
    report(Path(args.dir).resolve(), summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
