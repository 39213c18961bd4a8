"""`pendant latency`: end-to-end latency of the stack, sensor sample to CAN frame (to esc_output's
MotorThrusts publish with --bus none), and per hop, as analysis.py joins plant_sim's trace.

  pendant latency [--duration 20] [--rate 500] [--dds V|mixed] [--bus ...] [--out out/latency]
                  [--overhead] [--ddsperf-seconds 5]

One timed run of the whole stack at --rate (sensors.orientation_rate_hz, one more overlay; plant_sim
ticks follow), on a DDS domain of its own. Beside it: Cyclone's ddsperf ping/pong at the same rate
where the bus side runs (the DDS reference, one way = RTT/2 as ddsperf prints it), every process'
CPU time (utime + stime) and peak RSS (VmHWM) read from /proc every 0.2 s while it runs, and with
--overhead what the header's hop trace (40 bytes) costs: ddsperf with 200 and 240-byte payloads in
the order without, with, with, without (a linear drift of the load cancels), per DDS hop and over
the chain's four. Writes OUT/latency.json, latency_histogram.png, latency_timeseries.png and the
run's own files (summary.json, latency.csv, logs/).
"""
import json
import os
import platform
import re
import signal
import statistics
import subprocess
import threading
from pathlib import Path

from . import analysis, bus as buses, stack, supervisor
from .scenario import run

TRACE_BYTES = 40
OVERHEAD_PAYLOADS = [200, 200 + TRACE_BYTES, 200 + TRACE_BYTES, 200]
DDS_HOPS = 4  # attitude -> imu_ingest -> estimator -> controller -> esc_output
DDSPERF_LINE = re.compile(r"size (\d+) mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us "
                          r"99% ([\d.]+)us max ([\d.]+)us cnt (\d+)")


def add_parser(sub, desc):
    from .cli import add_common, add_timed, ROOT
    p = sub.add_parser("latency", help="end-to-end and per-hop latency")
    add_common(p, desc)
    add_timed(p)
    p.add_argument("--rate", type=float, default=500.0, help="attitude sample rate, Hz (500)")
    p.add_argument("--out", default=str(ROOT / "out" / "latency"))
    p.add_argument("--overhead", action="store_true",
                   help="also measure what the header's hop trace costs (ddsperf, 4 x 10 s)")
    p.add_argument("--ddsperf-seconds", type=float, default=5.0, help="0: no ddsperf reference")


def ddsperf(bus, seconds, rate, domain, size=200):
    """ddsperf ping here, pong where the bus side runs; one-way figures (RTT / 2) in us."""
    env = dict(os.environ)
    pong = bus.beside_bus(["ddsperf", "-i", str(domain), "-D", str(seconds + 20), "pong",
                           "waitset"], env, seconds + 20)
    try:  # a guest boots in about 5 s; intervals before the pong answers print no figures
        r = subprocess.run(["ddsperf", "-i", str(domain), "-D", str(seconds + 5), "ping",
                            f"{int(rate)}Hz", "size", str(size), "waitset"], capture_output=True,
                           text=True, timeout=seconds + 60, env=dict(env, **bus.host_env()))
    finally:
        pong.send_signal(signal.SIGTERM)
        try:
            pong.wait(30)
        except subprocess.TimeoutExpired:
            pong.kill()
            pong.wait()
    rows = [m for m in (DDSPERF_LINE.search(line) for line in r.stdout.splitlines()) if m]
    if not rows:
        return {"error": "no figures in ddsperf's output", "output": (r.stdout + r.stderr)[-2000:]}
    med = statistics.median(float(m.group(4)) for m in rows)
    p99 = max(float(m.group(6)) for m in rows)
    return {"median_us": round(med, 1), "p99_us": round(p99, 1), "rtt_median_us": round(2 * med, 1),
            "rtt_p99_us": round(2 * p99, 1), "samples": sum(int(m.group(8)) for m in rows),
            "rate_hz": rate, "payload_bytes": size, "bus": bus.name,
            "definition": "ddsperf ping/pong waitset, Cyclone DDS, ping here, pong beside the bus; "
                          "one way = RTT/2 as ddsperf prints it; median of the 1 s interval "
                          "medians, worst interval p99"}


def trace_overhead(runs):
    """The ABBA ddsperf runs of --overhead -> the cost of the header's hop trace, in us."""
    def pooled(size, key):
        vals = [r[key] for r in runs if r.get("payload_bytes") == size and key in r]
        return statistics.mean(vals) if len(vals) == 2 else None
    base, traced = OVERHEAD_PAYLOADS[0], OVERHEAD_PAYLOADS[1]
    doc = {"definition": f"ddsperf one way (RTT/2) with a {traced}-byte payload minus {base} bytes "
                         f"(the {TRACE_BYTES} bytes the hop trace adds to every header), two runs "
                         f"each in the order without/with/with/without, mean of the two; chain = "
                         f"{DDS_HOPS} DDS hops", "runs": runs}
    for key in ("median_us", "p99_us"):
        a, b = pooled(base, key), pooled(traced, key)
        per_hop = round(b - a, 2) if a is not None and b is not None else None
        doc[f"per_hop_delta_{key}"] = per_hop
        doc[f"chain_delta_{key}"] = round(per_hop * DDS_HOPS, 1) if per_hop is not None else None
    return doc


def sample_processes(bin_dir, names, stats, stop):
    """CPU time and peak RSS of this process' children started from bin_dir, every 0.2 s."""
    tick, me = os.sysconf("SC_CLK_TCK"), os.getpid()
    while not stop.is_set():
        for pid in filter(str.isdigit, os.listdir("/proc")):
            try:
                exe = os.readlink(f"/proc/{pid}/exe")
                fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
                if os.path.dirname(exe) != bin_dir or int(fields[1]) != me:
                    continue
                hwm = int(re.search(r"VmHWM:\s+(\d+)", Path(f"/proc/{pid}/status").read_text())[1])
                stats[int(pid)] = {"name": os.path.basename(exe), "peak_rss_kb": hwm,
                                   "cpu_s": (int(fields[11]) + int(fields[12])) / tick}
            except (OSError, TypeError, IndexError, ValueError):
                continue
        stop.wait(0.2)
    per_name = {}
    for s in stats.values():  # a restarted process: the pid that used the most CPU
        if s["name"] in names and s["cpu_s"] >= per_name.get(s["name"], {}).get("cpu_s", -1):
            per_name[s["name"]] = {"cpu_s": s["cpu_s"], "peak_rss_kb": s["peak_rss_kb"]}
    return per_name


def cmd_latency(args, desc):
    from .cli import check_out, timed
    if not 1.0 <= args.rate <= 4000.0 or args.duration <= 0:
        raise ValueError(f"--rate {args.rate} (1..4000 Hz) / --duration {args.duration} (> 0)")
    out = check_out(args.out)
    # Natively, other people's DDS processes may share the host: a domain of our own.
    os.environ.setdefault("PENDANT_DOMAIN", str(100 + os.getpid() % 100))
    domain = int(os.environ["PENDANT_DOMAIN"])
    opts = timed(args, desc, out, settings={"sensors": {"orientation_rate_hz": args.rate},
                                            "plant_sim": {"max_duration_s": args.duration + 60}})
    # The run's bus (an option may name it: --fc px4, --composed), so ddsperf measures where it runs.
    bus = buses.resolve(stack.bus_of(desc, opts.options, opts.bus),
                        stack.vendor_of(desc, opts.dds, "esc_output"), domain)
    doc = {}
    bus.setup(out)
    try:
        if args.ddsperf_seconds > 0:
            supervisor.log(f"ddsperf ping/pong, {args.ddsperf_seconds:g} s at {args.rate:g} Hz")
            doc["ddsperf"] = ddsperf(bus, args.ddsperf_seconds, args.rate, domain + 1)
        if args.overhead:
            seconds = max(args.ddsperf_seconds, 10.0)
            doc["tracing_overhead"] = trace_overhead([ddsperf(buses.Provider(), seconds, args.rate,
                                                              domain + 1, size)
                                                      for size in OVERHEAD_PAYLOADS])
    finally:
        bus.teardown()
    stats, stop = {}, threading.Event()
    names = {s for s in desc["processes"]} | {p.get("exe") for p in desc["processes"].values()
                                              if p and p.get("exe")}
    result = {}
    sampler = threading.Thread(target=lambda: result.update(sample_processes(
        opts.bin, names, stats, stop)))
    sampler.start()
    try:
        ok = run(opts, supervisor.stop_flag_on_signals()).ok
    finally:
        stop.set()
        sampler.join()
    summary = analysis.summarize(out, args.rate)
    figures, table = analysis.latency(out, args.rate)
    stack_doc = analysis.read_json(out / "stack.json", {})
    doc = dict(figures, **doc, rate_hz=args.rate, duration_s=args.duration, dds=args.dds,
               dds_per_process=stack_doc.get("dds_per_process"), can=stack_doc.get("bus"),
               bus=stack_doc.get("can"), processes=result, stack_ok=ok,
               machine={"host": platform.node(), "cpus": os.cpu_count(),
                        "kernel": platform.release(),
                        "loadavg_1min_after": round(os.getloadavg()[0], 2)})
    (out / "latency.json").write_text(json.dumps(doc, indent=2) + "\n")
    title = (f"{doc.get('samples', 0)} samples at {args.rate:g} Hz, dds {args.dds}, to the "
             f"{figures.get('end', '?')}, bus {doc['can']}, {platform.node()} "
             f"({os.cpu_count()} CPUs)")
    if doc.get("samples"):
        analysis.plot_latency(out, table, doc, title)
    print_summary(doc, out)
    return 0 if ok and summary and doc.get("samples") else 1


def fmt(v):
    return "-" if v is None else f"{v:.0f}"


def print_summary(doc, out):
    print(f"latency at {doc['rate_hz']:g} Hz, dds {doc['dds']}, bus {doc['bus']}: "
          f"{doc.get('samples', 0)} samples, {doc.get('lost', 0)} lost, "
          f"{doc.get('deadline_misses', 0)} deadline misses (> {doc.get('deadline_us', 0):.0f} us)")
    print(f"  {'':<12}{'p50':>8}{'p90':>8}{'p99':>8}{'p99.9':>8}{'max':>8}   us")
    for name, f in [("end to end", doc)] + list(doc.get("hops", {}).items()):
        print(f"  {name:<12}{fmt(f.get('p50_us')):>8}{fmt(f.get('p90_us')):>8}"
              f"{fmt(f.get('p99_us')):>8}{fmt(f.get('p999_us')):>8}{fmt(f.get('max_us')):>8}")
    d = doc.get("ddsperf", {})
    if "median_us" in d:
        print(f"  ddsperf one way (RTT/2): median {d['median_us']:.0f} us, p99 {d['p99_us']:.0f} us")
    o = doc.get("tracing_overhead")
    if o and o.get("chain_delta_median_us") is not None:
        print(f"  tracing overhead ({TRACE_BYTES} header bytes, ddsperf): "
              f"{o['per_hop_delta_median_us']:+.2f} us median / {o['per_hop_delta_p99_us']:+.2f} "
              f"us p99 per DDS hop, {o['chain_delta_median_us']:+.1f} / "
              f"{o['chain_delta_p99_us']:+.1f} us over the chain's {DDS_HOPS}")
    for name, p in sorted(doc.get("processes", {}).items()):
        print(f"  {name:<18} cpu {p['cpu_s']:6.2f} s   peak rss {p['peak_rss_kb'] / 1024:6.1f} MiB")
    print(f"  files: {out / 'latency.json'}, latency_histogram.png, latency_timeseries.png")
