#!/usr/bin/python3
"""Soak benchmark: the closed loop at 500 Hz for 10 minutes (not in CI; never fails on a slow
machine, it reports).

  bench/soak/soak.py [--duration 600] [--out out/soak] [--dds cyclonedds|fastdds|mixed]
                     [--bin build/release/bin] [--sample-every 5] [--bus auto|vcan|can:IFACE|guest|none]

--bus is the launcher's (launch/README.md). On the guest bus esc_output's RSS and CPU are those of
its host-side wrapper, not of the process in the guest.
It starts the stack with the launcher's `up` (pt, LQR, plant_sim), arms, and for --duration seconds samples every
process' RSS (/proc/PID/status VmRSS) and CPU time (/proc/PID/stat utime + stime). Health
snapshots (pendantctl snapshot) after a 20 s warm-up and at the end give the per-hop sample counts.
Writes OUT/soak.json:
  lost_samples     missing_periods: attitude samples (control periods) plant_sim published in the
                   window minus RawCommands esc_output sent that followed a command (target 0);
                   per hop the samples one stage published and the next did not take in; what
                   stages drop by design (see sample_accounting)
  deadline_misses  esc_output command timeouts (20 ms without a command), plant_sim 1 kHz loop
                   overruns, and sample -> CAN latencies above one control period (2 ms) from
                   the analysis' latency.csv
  rss_kib          per process: first / last / max after the warm-up, growth = last - first
  cpu_percent      per process: CPU time over wall time in the window (100 = one core)
  restarts         per process (the supervisor's count; target 0)
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(ROOT / "launch"))
from pendant_launch import analysis, cli  # noqa: E402
WARMUP_S = 20.0
CLK_TCK = os.sysconf("SC_CLK_TCK")


def read_proc(pid):
    """(rss KiB, cpu seconds) of a live process, or None."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
        rss = next(int(line.split()[1]) for line in status.splitlines() if line.startswith("VmRSS:"))
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        cpu = (int(fields[11]) + int(fields[12])) / CLK_TCK  # utime, stime (fields 14, 15)
        return rss, cpu
    except (OSError, StopIteration, IndexError, ValueError):
        return None


def snapshot(args, env, path, names):
    """Health of every service; pendantctl listens longer on a slow guest (DDS discovery)."""
    services = {}
    for listen in (3.0, 6.0, 12.0):
        subprocess.run([str(Path(args.bin) / "pendantctl"), "snapshot", "--out", str(path),
                        "--listen", str(listen)], env=env, timeout=90, check=False)
        try:
            services = (json.loads(path.read_text()) or {}).get("services", {}) or {}
        except (OSError, ValueError):
            services = {}
        if all(n in services for n in names):
            break
    return services


def counter(services, svc, name):
    return services.get(svc, {}).get("counters", {}).get(name, 0)


def report_time(services, svc):
    """When svc read the counters of its newest report, ns CLOCK_MONOTONIC; None if unknown."""
    t = services.get(svc, {}).get("timestamp_ns")
    return t if isinstance(t, int) and t > 0 else None


def common_time(services):
    """The snapshot's reference instant: the newest report's time (the others are extrapolated)."""
    times = [t for t in (report_time(services, s) for s in services) if t is not None]
    return max(times) if times else None


def window(first, last, svc, name):
    """A counter's increase between the two snapshots; None without a report from svc.

    Services report their health at a few Hz, so in one snapshot each service's counters were read
    at a different instant, up to a report period (250 ms) apart: at 600 samples/s that skew alone
    looks like ~150 samples lost or gained between two stages. Each counter is therefore moved to
    the snapshot's common instant at its own mean rate over the window (the correction spans at
    most one report period, so its error is a sample or two)."""
    if svc not in first or svc not in last:
        return None  # no health report from it: unknown, not zero
    raw = counter(last, svc, name) - counter(first, svc, name)
    t0, t1 = report_time(first, svc), report_time(last, svc)
    c0, c1 = common_time(first), common_time(last)
    if None in (t0, t1, c0, c1) or t1 <= t0:
        return raw  # a pendantctl without report times: unaligned
    rate = raw / (t1 - t0)
    return round(raw + rate * ((c1 - t1) - (c0 - t0)))


def sample_accounting(first, last):
    """Sensor samples through the chain, from the services' health counters over the window.

    Every attitude (500 Hz) and velocity (100 Hz) sample becomes a measurement (imu_ingest), an
    estimate and a wrench command, so the chain runs at 600 Hz up to the controller. The command
    topic keeps only the newest sample (depth 1, exclusive ownership): when a velocity sample shares
    its period with an attitude sample, esc_output takes the newer of the two commands, by design.
    So the end-to-end figure is per control period: RawCommands that followed a command against
    attitude samples (missing_periods > 0: periods without a command), and per hop the samples one
    stage published that the next did not take in, net of what a stage rejects by design (counted
    separately)."""
    def w(svc, name):
        return window(first, last, svc, name)

    def minus(a, *bs):
        return None if a is None or any(b is None for b in bs) else a - sum(bs)

    att, vel = w("plant_sim", "attitude_pub"), w("plant_sim", "velocity_pub")
    sensor = None if att is None or vel is None else att + vel
    hops = {
        "plant_sim -> imu_ingest (published measurements)": minus(sensor, w("imu_ingest", "published")),
        "imu_ingest -> estimator (measurements received)": minus(w("imu_ingest", "published"),
                                                                 w("estimator", "measurements")),
        "estimator -> controller (estimates received)": minus(w("estimator", "published"),
                                                              w("controller", "estimates")),
    }
    sent = minus(w("esc_output", "sent"), w("esc_output", "zero_sent"))  # followed a command
    return {
        "missing_periods": None if sent is None or att is None else max(0, att - sent),
        "commands_per_attitude_sample": None if not att or sent is None else round(sent / att, 4),
        "per_hop": hops,
        "rejected_by_design": {
            "imu_ingest stale / unavailable": (w("imu_ingest", "stale"), w("imu_ingest", "unavailable")),
            "estimator out of order / gated": (w("estimator", "out_of_order"), w("estimator", "gated")),
            "commands coalesced by the depth-1 command topic":
                minus(w("controller", "published"), w("esc_output", "commands")),
        },
        "counts": {f"{s}.{c}": w(s, c) for s, c in [
            ("plant_sim", "attitude_pub"), ("plant_sim", "velocity_pub"), ("imu_ingest", "published"),
            ("estimator", "measurements"), ("estimator", "published"), ("controller", "estimates"),
            ("controller", "published"), ("esc_output", "commands"), ("esc_output", "sent")]},
        "note": "counters aligned to one instant per snapshot at each counter's mean rate "
                "(services report at 4 Hz); a hop can be off by a sample or two",
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--out", default=str(ROOT / "out" / "soak"))
    ap.add_argument("--dds", default="cyclonedds", choices=["cyclonedds", "fastdds", "mixed"])
    ap.add_argument("--bin", default=str(ROOT / "build" / "release" / "bin"))
    ap.add_argument("--sample-every", type=float, default=5.0)
    ap.add_argument("--bus", default="auto", help="the launcher's --bus (default auto)")
    args = ap.parse_args()
    out = Path(args.out).resolve()
    if out.is_relative_to("/tmp"):
        sys.exit("soak: --out must not be under /tmp (a guest has a private /tmp)")
    out.mkdir(parents=True, exist_ok=True)
    run_dir, plant_out = out / "rundir", out / "plant"
    os.environ.setdefault("PENDANT_DOMAIN", "160")
    pctl = [str(Path(args.bin) / "pendantctl")]
    names = ["esc_output", "controller", "estimator", "imu_ingest", "plant_sim"]
    if cli.main(["up", "--run-dir", str(run_dir), "--bin", args.bin, "--dds", args.dds,
                 "--plant-out", str(plant_out), "--bus", args.bus]) != 0:
        sys.exit("soak: pendant up failed")
    _, env = cli.ctl_env(run_dir)
    bus_name = json.loads((run_dir / "status.json").read_text())["can"]
    samples = {}
    try:
        subprocess.run(pctl + ["wait", "--ready", ",".join(names), "--timeout", "90"], env=env,
                       check=True, timeout=120)
        subprocess.run(pctl + ["arm"], env=env, check=True, timeout=60)
        t_arm = time.monotonic()
        time.sleep(WARMUP_S)
        first = snapshot(args, env, out / "health_start.json", names)
        t_first = time.monotonic()
        end = t_first + args.duration
        while True:
            st = json.loads((run_dir / "status.json").read_text())["processes"]
            now = time.monotonic()
            for name, s in st.items():
                r = read_proc(s["pid"]) if s.get("pid") else None
                if r:
                    samples.setdefault(name, []).append((now - t_first, s["pid"], r[0], r[1]))
            if now >= end:
                break
            time.sleep(min(args.sample_every, max(0.0, end - now)))
        last = snapshot(args, env, out / "health_end.json", names)
        t_last = time.monotonic()
        restarts = {n: s.get("restarts") for n, s in
                    json.loads((run_dir / "status.json").read_text())["processes"].items()}
    finally:
        cli.main(["down", "--run-dir", str(run_dir)])
    analysis.summarize(plant_out, plots=False)

    lost = sample_accounting(first, last)
    lat_path = plant_out / "latency.csv"
    late, lat_n = None, 0
    if lat_path.exists():
        rows = lat_path.read_text().splitlines()[1:]
        lat = [float(r.split(",")[1]) for r in rows if "," in r]
        lat_n, late = len(lat), sum(v > 2000.0 for v in lat)
    try:
        summary = json.loads((plant_out / "summary.json").read_text())
    except (OSError, ValueError):
        summary = {}
    rss, cpu = {}, {}
    for name, rows in samples.items():
        pid0 = rows[0][1]
        same = [r for r in rows if r[1] == pid0]  # a restarted process starts a new series
        rss[name] = {"first": same[0][2], "last": same[-1][2], "max": max(r[2] for r in same),
                     "growth": same[-1][2] - same[0][2], "samples": len(same)}
        wall = same[-1][0] - same[0][0]
        cpu[name] = round(100.0 * (same[-1][3] - same[0][3]) / wall, 1) if wall > 0 else None
    report = {
        "machine": f"{platform.node()} {platform.machine()} {os.cpu_count()} cpu(s) visible, "
                   f"bus {bus_name}",
        "dds": args.dds, "can": bus_name, "duration_s": t_last - t_first, "rate_hz": 500,
        "lost_samples": lost,
        "deadline_misses": {"esc_output_command_timeouts": window(first, last, "esc_output", "timeouts"),
                            "esc_output_stale_source": window(first, last, "esc_output", "stale_source"),
                            "esc_output_failsafe_entries": window(first, last, "esc_output", "failsafe"),
                            "plant_sim_overruns": window(first, last, "plant_sim", "overruns"),
                            "latency_over_2ms": late, "latency_samples": lat_n,
                            "latency_p99_us": summary.get("latency", {}).get("p99_us")},
        "rss_kib": rss, "cpu_percent": cpu, "restarts": restarts,
        "armed_for_s": time.monotonic() - t_arm,
    }
    (out / "soak.json").write_text(json.dumps(report, indent=2))
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
