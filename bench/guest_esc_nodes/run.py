#!/usr/bin/python3
"""What the simulated ESC nodes in the user-mode-linux guest cost (issue 21): the main job on the
guest bus (`pendant sim --bus guest`: esc_output and vcan0 in the guest, the rest natively) with the
ESC nodes beside esc_output (default: plant_sim applies the thrusts they decoded from the frames)
and without them (`--no-esc-nodes`: plant_sim applies esc_output's MotorThrusts reports),
alternated ABBA so load drift hits both alike. Per run: settling time, sensor-sample-to-CAN-frame
latency (the guest's candump), commands esc_output refused as stale, the Status frames the loop
saw, and the guest's CPU (host CPU time of the run's user-mode-linux processes over the run).

  bench/guest_esc_nodes/run.py [--pairs 1] [--duration 20] [--swap-at 10]
                               [--out out/bench_guest_esc_nodes]
                               [--json bench/results/guest_esc_nodes.json] [-- SIM ARGS...]
SIM ARGS go to every run (e.g. `-- --platform ma`).
Needs root and /dev/net/tun (the TAP link), a release build, and a kernel without CAN (or it
exits 77).
"""
import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent
BIN = ROOT / "build" / os.environ.get("PENDANT_PRESET", "release") / "bin"
PYTHON = "/usr/bin/python3"
CLK_TCK = os.sysconf("SC_CLK_TCK")


def uml_cpu_s(marker):
    """CPU time (user + system, s) of the user-mode-linux processes whose guest command mentions
    `marker` (the run's out dir): with-vcan writes the command into <uml run dir>/cmd.sh."""
    total = 0.0
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
            if not cmd or not cmd[0].endswith(b"linux.uml"):
                continue
            init = next((a[5:].decode() for a in cmd if a.startswith(b"init=")), None)
            if init is None or marker not in (Path(init).parent / "cmd.sh").read_text():
                continue
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / CLK_TCK
        except (OSError, ValueError, IndexError):
            continue
    return total


class CpuSampler(threading.Thread):
    """Samples the guest's CPU time every 0.5 s; keeps the peak (the processes' times only grow
    while they live, and they are gone once the guest halts)."""

    def __init__(self, marker):
        super().__init__(daemon=True)
        self.marker, self.peak, self.first, self.first_t, self.peak_t = marker, 0.0, None, None, None
        self.stop = False

    def run(self):
        while not self.stop:
            v = uml_cpu_s(self.marker)
            if v > 0:
                if self.first is None:
                    self.first, self.first_t = v, time.monotonic()
                if v >= self.peak:
                    self.peak, self.peak_t = v, time.monotonic()
            time.sleep(0.5)


def sim(args, with_nodes, out):
    """The launcher's timed run on the guest bus (the release build's binaries)."""
    argv = [PYTHON, "-m", "pendant_launch", "sim", "--bin", str(BIN), "--bus", "guest",
            "--duration", f"{args.duration:g}", "--swap-at", f"{args.swap_at:g}",
            "--out", str(out)] + ([] if with_nodes else ["--no-esc-nodes"]) + args.sim_args
    return subprocess.run(argv, env=dict(os.environ, PYTHONPATH=str(ROOT / "launch")),
                          capture_output=True, text=True)


def one_run(args, with_nodes, out):
    out.mkdir(parents=True, exist_ok=True)
    sampler = CpuSampler(str(out))
    sampler.start()
    t0 = time.monotonic()
    r = sim(args, with_nodes, out)
    sampler.stop = True
    sampler.join()
    (out / "sim.log").write_text(r.stdout + r.stderr)
    try:
        s = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        s = {}
    svc = s.get("services", {})
    esc = svc.get("esc_output", {}).get("counters", {})
    plant = svc.get("plant_sim", {}).get("counters", {})
    lat = s.get("latency", {})
    span = (sampler.peak_t - sampler.first_t) if sampler.first_t is not None else 0.0
    return {
        "esc_nodes": with_nodes, "rc": r.returncode, "ok": s.get("ok", False),
        "settling_s": s.get("settling_time_s"),
        "p50_ms": (lat.get("p50_us") or 0) / 1000, "p99_ms": (lat.get("p99_us") or 0) / 1000,
        "stale": esc.get("stale_source"), "timeouts": esc.get("timeouts"),
        "esc_status": esc.get("esc_status"), "status_tx": plant.get("status_tx"),
        "plant_commands_rx": plant.get("commands_rx"), "esc_commands": esc.get("commands"),
        "report_gaps": plant.get("remote_long_gaps"),
        "max_report_gap_ms": (plant["remote_max_gap_us"] / 1000
                              if plant.get("remote_max_gap_us") is not None else None),
        "guest_cpu_s": sampler.peak, "guest_cpu_pct": 100 * (sampler.peak - (sampler.first or 0)) / span if span > 0 else None,
        "wall_s": time.monotonic() - t0,
    }


def med(rows, key):
    v = [r[key] for r in rows if r.get(key) is not None]
    return round(statistics.median(v), 3) if v else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pairs", type=int, default=1, help="ABBA blocks (4 runs each)")
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--swap-at", type=float, default=10.0)
    ap.add_argument("sim_args", nargs="*", help="after --: more arguments of every pendant sim")
    ap.add_argument("--out", default=str(ROOT / "out" / "bench_guest_esc_nodes"))
    ap.add_argument("--json", default=str(ROOT / "bench" / "results" / "guest_esc_nodes.json"))
    ap.add_argument("--rows", default=None,
                    help="rebuild the JSON from this run's printed rows (and --out's run dirs)")
    ap.add_argument("--uptime-before", default=None, help="with --rows: the uptime printed then")
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT / "launch"))
    from pendant_launch import bus
    from pendant_launch.bus import guest
    if not args.rows and (bus.vcan_available() or not guest.available()):
        print("guest_esc_nodes: needs a kernel without CAN (else the nodes run in plant_sim), "
              f"root and /dev/net/tun ({guest.unavailable_reason() or 'this kernel has CAN'})")
        return 77
    uptime_before = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"uptime before: {uptime_before}", flush=True)
    rows = []
    order = [True, False, False, True] * args.pairs
    if args.rows:  # rebuild the JSON from recorded rows (their run dirs give the counters)
        for line in Path(args.rows).read_text().splitlines():
            if line.startswith("{"):
                rows.append(json.loads(line))
        for i, r in enumerate(rows):
            d = Path(args.out) / f"run{i}_{'nodes' if r['esc_nodes'] else 'none'}"
            svc = json.loads((d / "summary.json").read_text()).get("services", {})
            r["status_tx"] = svc.get("plant_sim", {}).get("counters", {}).get("status_tx")
            r["esc_commands"] = svc.get("esc_output", {}).get("counters", {}).get("commands")
        uptime_before = args.uptime_before or uptime_before
    else:
        for i, with_nodes in enumerate(order):
            r = one_run(args, with_nodes,
                        Path(args.out) / f"run{i}_{'nodes' if with_nodes else 'none'}")
            rows.append(r)
            print(json.dumps(r), flush=True)
    uptime_after = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"uptime before: {uptime_before}; after: {uptime_after}")
    cols = ["ESC nodes in the guest", "run", "settling s", "latency p50 ms", "latency p99 ms",
            "commands at esc_output", "stale refused", "command timeouts", "esc_output Status rx",
            "Status frames sent", "report gaps > 20 ms", "longest report gap ms", "guest CPU %"]
    table = [[("yes" if r["esc_nodes"] else "no"), i, r["settling_s"], round(r["p50_ms"], 2),
              round(r["p99_ms"], 2), r.get("esc_commands"), r["stale"], r["timeouts"],
              r["esc_status"], r["status_tx"], r.get("report_gaps"), r.get("max_report_gap_ms"),
              None if r["guest_cpu_pct"] is None else round(r["guest_cpu_pct"], 1)]
             for i, r in enumerate(rows)]
    summary = []
    for flag in (True, False):
        sel = [r for r in rows if r["esc_nodes"] == flag]
        damped = sum(1 for r in sel if r["settling_s"] is not None)
        summary.append([("yes" if flag else "no"), len(sel), damped, med(sel, "settling_s"),
                        med(sel, "p50_ms"), med(sel, "p99_ms"), med(sel, "esc_commands"),
                        med(sel, "stale"), med(sel, "timeouts"), med(sel, "esc_status"),
                        med(sel, "status_tx"), med(sel, "report_gaps"),
                        med(sel, "max_report_gap_ms"), med(sel, "guest_cpu_pct")])
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    cpu = next((l.split(":", 1)[1].strip() for l in Path("/proc/cpuinfo").read_text().splitlines()
                if l.startswith("model name")), "?")
    for t in (summary, table):  # a setting without a figure (no reports without the nodes): "-"
        for row in t:
            row[:] = ["-" if v is None else v for v in row]
    result = {
        "id": "guest_esc_nodes",
        "title": "Simulated ESC nodes beside esc_output in the user-mode-linux guest: what they cost",
        "command": f"bench/guest_esc_nodes/run.py --pairs {args.pairs} --duration "
                   f"{args.duration:g} --swap-at {args.swap_at:g}"
                   + (" -- " + " ".join(args.sim_args) if args.sim_args else ""),
        "date": datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0).isoformat(),
        "commit": commit,
        "host": f"{os.cpu_count()} cores, {cpu}, kernel {platform.release()} "
                f"(uptime before: {uptime_before}; after: {uptime_after})",
        "uml": True,
        "tables": [
            {"caption": "Medians per setting (ABBA order; UML figures: one slow guest CPU)",
             "columns": ["ESC nodes in the guest", "runs", "damped (of runs)",
                         "settling s (median of damped)"] + cols[3:], "rows": summary},
            {"caption": "Every run, in the order run", "columns": cols, "rows": table}],
        "notes": [
            f"Main job: pendant sim --bus guest (pt / lqr, swap to pdplus at {args.swap_at:g} s, "
            "Cyclone DDS): esc_output and vcan0 in a user-mode-linux guest, the rest natively over "
            "a TAP link.",
            "yes (the default): tools/esc_nodes runs 6 simulated DroneCAN ESC nodes on the guest's "
            "vcan0 at SCHED_FIFO 60 (deploy/config/simulation.yaml); they decode esc_output's "
            "RawCommand frames, answer with esc.Status (esc_sim.status_rate_hz, 10 Hz in the "
            "simulation overlay) and NodeStatus, and publish the decoded thrusts "
            "(pendant/sim/esc_node_thrusts) that plant_sim --remote-escs applies. no "
            "(--no-esc-nodes): plant_sim applies esc_output's MotorThrusts reports and no Status "
            "frame is sent.",
            "Settling: every |q_i| < 0.01 rad from then on (plant_sim summary). Latency: attitude "
            "sample publish -> kernel receive of the last RawCommand frame (candump in the guest, "
            "on the host's clock). Stale refused: esc_output's stale_source counter (commands "
            "older than 20 ms at the guest). Guest CPU: host CPU time of the run's linux.uml "
            "processes over the sampled span, percent of one core. Report gaps: intervals between "
            "two EscNodeThrusts reports at plant_sim over 20 ms (plant_sim's remote_long_gaps; "
            "meanwhile the rotors follow the last reported target), and the longest.",
            "A guest's figures are an upper bound and vary with the host's load (uptime above): "
            "compare the settings side by side, not with other days."],
    }
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
