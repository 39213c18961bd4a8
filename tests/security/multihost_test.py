#!/usr/bin/env python3
"""The vehicle and a ground station on two hosts: network namespaces joined by a lossy link
(issue 20, item 5).

  multihost_test.py --root SRC --bin DIR --out DIR [--secure] [--dds V] [--bench FILE.json]

Topology (made here, removed at the end; root needed, else exit 77):
  "vehicle" namespace: the whole stack (`pendant up --bus none`: services and plant_sim)
        veh0 10.77.0.1/24 -- lv  [ "link" namespace: lossy_link.py lv <-> lg ]  lg -- gnd0 10.77.0.2/24
  "ground" namespace: pendantctl as the operator, and pendant-record recording the vehicle's
                     topics into OUT/ground.mcap for the whole run (secure: the recorder identity)
Discovery by multicast across the link (both vendors' defaults; a multicast route on each end).

The run, times from the ground's arm command:
  clean     the operator's `pendantctl wait --ready` and `arm` from the ground
  impaired  10 % loss and 50 ms delay each way: a controller switch from the ground arrives (answered
            on active_controller), a fresh `pendantctl snapshot` from the ground sees every service
            report its health (status keeps updating), the vehicle's loop runs on
  cut       every frame dropped for longer than any DDS lease (12 s): the vehicle stays armed
            (esc_output's thrust reports never say disarmed) and keeps following commands
  restored  the ground sees the services again and disarms the vehicle (the disarm arrives)
With --ground-link-timeout-ms T (the vehicle's esc_output.ground_link_timeout_ms set to T, the
ground running `pendantctl heartbeat` from before the arm): the impaired link keeps the vehicle
armed; the cut disarms it, its first disarmed report no earlier than T - 1 s after the cut (the
last heartbeats before it may be lost to the impairment) and no later than T + 300 ms (frames in
flight at the cut still arrive 50 ms late; esc_output's next period on a loaded host); it stays
disarmed after the link is back until an operator arms.
Checks: those; the ground's recording holds the vehicle's loop (attitude, estimate, wrench, thrusts)
and health messages, received over the link; and the loop damps: every |q_i| < 0.01 rad from
plant_sim's settling time up to the disarm (the ground's, or the cut with --ground-link-timeout-ms;
disarmed, nothing holds the yaw and a residual rate drifts it). Latency (attitude sample published
-> esc_output's thrusts published, from plant_sim's trace: one host's CLOCK_MONOTONIC, the
vehicle's) is printed per phase; with --bench the phases are clean, impaired, impaired, clean (ABBA)
with a live `pendantctl status` on the ground pulling the status streams over the link beside the
ground's recorder, and the figures go to FILE.json (the bench/results schema). Figures are not
bounds: performance lives in benchmarks.
"""
import argparse
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from stack_checks import ZERO_DISARMED, ZERO_NONE, Checks, percentile, recorded

SKIP = 77
VEHICLE_IP, GROUND_IP = "10.77.0.1", "10.77.0.2"
SERVICES = "imu_ingest,estimator,controller,esc_output,plant_sim"
CHECKS = Checks("multihost")
log = CHECKS.log


class Namespace:
    """A network namespace held by a sleeping process (no name in /run/netns: nothing global)."""

    def __init__(self, name):
        self.name = name
        self.holder = subprocess.Popen(["unshare", "--net", "sleep", "86400"],
                                       stdin=subprocess.DEVNULL)
        for _ in range(100):  # until the holder is in its own namespace
            try:
                if os.readlink(f"/proc/{self.holder.pid}/ns/net") != os.readlink("/proc/self/ns/net"):
                    break
            except OSError:
                pass
            time.sleep(0.02)

    def argv(self, *cmd):
        return ["nsenter", "-t", str(self.holder.pid), "-n", "--", *cmd]

    def run(self, *cmd, check=True, **kw):
        return subprocess.run(self.argv(*cmd), check=check, **kw)

    def popen(self, *cmd, **kw):
        return subprocess.Popen(self.argv(*cmd), **kw)

    def close(self):
        self.holder.kill()
        self.holder.wait()


def make_topology(out):
    vehicle, ground, link = Namespace("vehicle"), Namespace("ground"), Namespace("link")
    link.run("ip", "link", "add", "veh0", "type", "veth", "peer", "name", "lv")
    link.run("ip", "link", "add", "gnd0", "type", "veth", "peer", "name", "lg")
    link.run("ip", "link", "set", "veh0", "netns", str(vehicle.holder.pid))
    link.run("ip", "link", "set", "gnd0", "netns", str(ground.holder.pid))
    for dev in ("lv", "lg"):
        link.run("ip", "link", "set", dev, "up")
    for ns, dev, ip in ((vehicle, "veh0", VEHICLE_IP), (ground, "gnd0", GROUND_IP)):
        ns.run("ip", "link", "set", "lo", "up")
        ns.run("ip", "addr", "add", f"{ip}/24", "dev", dev)
        ns.run("ip", "link", "set", dev, "up")
        ns.run("ip", "route", "add", "224.0.0.0/4", "dev", dev)  # multicast discovery
    relay = link.popen(sys.executable, str(Path(__file__).with_name("lossy_link.py")), "lv", "lg",
                       "--delay-ms", "50", "--loss", "0.10", "--stats", str(out / "link.json"),
                       stdout=open(out / "link.log", "w"), stderr=subprocess.STDOUT)
    time.sleep(0.5)
    return vehicle, ground, link, relay


def set_link(relay, mode, marks):
    relay.send_signal({"clean": signal.SIGHUP, "impaired": signal.SIGUSR1,
                       "cut": signal.SIGUSR2}[mode])
    marks.append((mode, time.monotonic_ns()))
    log(f"link: {mode}")


def ground_ctl(args, ground, env, *words, timeout=60):
    r = ground.run(str(Path(args.bin) / "pendantctl"), *words, check=False, env=env,
                   capture_output=True, text=True, timeout=timeout)
    log(f"ground: pendantctl {' '.join(words)} -> {r.returncode} {r.stdout.strip()[:200]} "
        f"{r.stderr.strip()[:300]}")
    return r


def latency_by_phase(trace, marks, end_ns):
    """p50/p99/max (us) and count of attitude-published -> thrusts-published per phase window."""
    rows = []
    with open(trace, newline="") as f:
        for r in csv.DictReader(f):
            if int(r["zero_reason"]) != ZERO_NONE or int(r["upstream_count"]) < 1:
                continue
            rows.append((int(r["published_ns"]), (int(r["published_ns"]) -
                                                  int(r["upstream_0_ns"])) / 1e3))
    phases = []
    for i, (mode, t0) in enumerate(marks):
        t1 = marks[i + 1][1] if i + 1 < len(marks) else end_ns
        lat = [v for t, v in rows if t0 <= t < t1]
        phases.append({"phase": mode, "seconds": (t1 - t0) / 1e9, "samples": len(lat),
                       "p50_us": percentile(lat, 50), "p99_us": percentile(lat, 99),
                       "max_us": max(lat, default=None)})
    return phases


def thrust_reports(trace):
    """esc_output's thrust reports in plant_sim's trace: [(published_ns, zero_reason)]."""
    with open(trace, newline="") as f:
        return [(int(r["published_ns"]), int(r["zero_reason"])) for r in csv.DictReader(f)]


def disarmed_between(reports, t0, t1):
    return sum(1 for t, z in reports if t0 <= t < t1 and z == ZERO_DISARMED)


def settled_before(timeseries, t_end_s, tol_rad=0.01):
    """plant_sim's settling time (s after the arm) judged over [0, t_end_s]: the first time after
    which every |q_i| < tol_rad up to t_end_s; None when it never settles before it."""
    settle, seen = None, False
    with open(timeseries, newline="") as f:
        for r in csv.DictReader(f):
            t = float(r["t_s"])
            if t > t_end_s:
                break
            seen = True
            if max(abs(float(r[f"q{i}"])) for i in range(1, 6)) >= tol_rad:
                settle = None
            elif settle is None:
                settle = t
    return settle if seen else None


def first_disarmed_after(reports, t0):
    return min((t for t, z in reports if t >= t0 and z == ZERO_DISARMED), default=None)


def live_after(reports, t0):
    return sum(1 for t, z in reports if t > t0 and z == 0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", required=True)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--dds", default="cyclonedds", choices=["cyclonedds", "fastdds"])
    ap.add_argument("--secure", action="store_true", help="DDS Security (a folder made here)")
    ap.add_argument("--bench", default=None, metavar="FILE.json")
    ap.add_argument("--phase-s", type=float, default=None, help="seconds per phase")
    ap.add_argument("--ground-link-timeout-ms", type=float, default=0.0,
                    help="the vehicle's esc_output.ground_link_timeout_ms (0: the shipped never)")
    args = ap.parse_args()
    if os.geteuid() != 0:
        log("needs root (network namespaces, veth): skipped")
        return SKIP
    root, out = Path(args.root).resolve(), Path(args.out).resolve()
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    phase_s = args.phase_s or (10.0 if args.bench else 6.0)
    c = CHECKS
    env = dict(os.environ, PENDANT_DDS=args.dds, PENDANT_CAN_MODE="none (DDS only)")
    for k in ("PENDANT_SECURITY_DIR", "PENDANT_SECURITY_IDENTITY", "CYCLONEDDS_URI",
              "PENDANT_FASTDDS_INTERFACE"):
        env.pop(k, None)
    extra = []
    if args.secure:
        sec = out / "security"
        subprocess.run([sys.executable, str(root / "deploy" / "security" / "pendant-security"),
                        "init", str(sec), "--dds", args.dds, "--name", "multihost"], check=True)
        extra = ["--secure", str(sec)]
        env["PENDANT_SECURITY_DIR"] = str(sec)  # the ground's copy (operator identity)
    link_timeout_ns = int(args.ground_link_timeout_ms * 1e6)
    if link_timeout_ns:
        import yaml  # Debian's PyYAML, as the launcher's
        cfg = yaml.safe_load((root / "deploy" / "config" / "pendant.yaml").read_text())
        cfg["esc_output"]["ground_link_timeout_ms"] = args.ground_link_timeout_ms
        (out / "vehicle.yaml").write_text(yaml.safe_dump(cfg))
        extra += ["--config", str(out / "vehicle.yaml")]
    vehicle, ground, link, relay = make_topology(out)
    run_dir, plant = out / "vehicle_run", out / "plant"
    stack = [sys.executable, "-m", "pendant_launch"]  # the launcher (launch/README.md)
    env["PYTHONPATH"] = str(root / "launch")
    aux = []
    marks = []
    try:
        vehicle.run(*stack, "up", "--no-record", "--bin", args.bin, "--platform", "pt", "--controller", "lqr",
                    "--dds", args.dds, "--bus", "none", "--run-dir", str(run_dir),
                    "--plant-out", str(plant), *extra, env=env)
        if link_timeout_ns:  # the ground link the vehicle now watches
            aux.append(ground.popen(str(Path(args.bin) / "pendantctl"), "heartbeat", env=env,
                                    stdout=open(out / "heartbeat.log", "w"),
                                    stderr=subprocess.STDOUT))
        # The ground's recorder, as a ground station logs a flight (its default identity).
        recorder = ground.popen(str(Path(args.bin) / "pendant-record"), "--out",
                                str(out / "ground.mcap"), "--stats", str(out / "ground.stats.json"),
                                env=env, stdout=open(out / "ground_record.log", "w"),
                                stderr=subprocess.STDOUT)
        aux.append(recorder)
        r = ground_ctl(args, ground, env, "wait", "--ready", SERVICES, "--timeout", "60",
                       timeout=90)
        c.check("ground sees every service (discovery across the link)", r.returncode == 0,
                f"pendantctl wait --ready -> {r.returncode}")
        r = ground_ctl(args, ground, env, "arm", "--timeout", "30")
        c.check("arm from the ground arrives", r.returncode == 0, f"pendantctl arm -> {r.returncode}")
        armed_ns = time.monotonic_ns()
        marks.append(("clean", armed_ns))
        if args.bench:
            aux.append(ground.popen(str(Path(args.bin) / "pendantctl"), "status", env=env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
            time.sleep(phase_s)
            for mode in ("impaired", "impaired", "clean"):
                set_link(relay, mode, marks)
                time.sleep(phase_s)
        else:
            time.sleep(phase_s)
            set_link(relay, "impaired", marks)
            t_imp = time.monotonic()
            r = ground_ctl(args, ground, env, "controller", "pdplus", "--timeout", "30")
            c.check("a controller switch from the ground arrives over 10 % loss and 50 ms",
                    r.returncode == 0, f"pendantctl controller pdplus -> {r.returncode}")
            # A fresh participant: it must discover every service over the lossy link first
            # (SPDP/SEDP messages lost at 10 % are resent at the vendors' periods of seconds).
            # Secure, it first completes a handshake with each of the five participants: three
            # messages of several kB, IP-fragmented, so one lost frame of about a dozen loses the
            # attempt (about 0.3 of the attempts get through at 10 % loss), each resent at the
            # vendor's handshake timeout; then the key exchange per endpoint. So a longer listen,
            # ended once every service and the active controller were heard.
            r = ground_ctl(args, ground, env, "snapshot", "--out", str(out / "ground_snapshot.json"),
                           "--listen", "20" if args.secure else "8", "--until", SERVICES)
            snap = {}
            if r.returncode == 0 and (out / "ground_snapshot.json").exists():
                snap = json.loads((out / "ground_snapshot.json").read_text())
            seen = sorted(snap.get("services", {}))
            c.check("status keeps updating on the ground over the impaired link",
                    all(s in seen for s in SERVICES.split(",")),
                    f"a fresh pendantctl heard health from {seen}; active controller "
                    f"{snap.get('active_controller')!r}")
            time.sleep(max(0.0, phase_s - (time.monotonic() - t_imp)))
            set_link(relay, "cut", marks)
            cut_ns = time.monotonic_ns()
            time.sleep(12.0)  # longer than either vendor's participant lease (10 s, 20 s: facts)
            set_link(relay, "clean", marks)
            restored_ns = time.monotonic_ns()
            r = ground_ctl(args, ground, env, "wait", "--ready", SERVICES, "--timeout", "40",
                           timeout=60)
            c.check("ground sees the services again once the link is back", r.returncode == 0,
                    f"pendantctl wait --ready -> {r.returncode}")
            disarm_ns = time.monotonic_ns()
            r = ground_ctl(args, ground, env, "disarm", "--timeout", "30")
            c.check("disarm from the ground arrives", r.returncode == 0,
                    f"pendantctl disarm -> {r.returncode}")
        end_ns = time.monotonic_ns()
    finally:
        for a in aux:
            a.send_signal(signal.SIGTERM)
            try:
                a.wait(10)
            except subprocess.TimeoutExpired:
                a.kill()
        vehicle.run(*stack, "down", "--run-dir", str(run_dir), check=False, env=env)
        relay.send_signal(signal.SIGTERM)
        relay.wait(10)
        for ns in (vehicle, ground, link):
            ns.close()
    trace = plant / "trace_thrusts.csv"
    if not trace.exists():
        c.check("plant_sim wrote its trace", False, f"{trace} missing (see {run_dir}/logs)")
        return 1
    written, missing = recorded(out / "ground.stats.json", [
        "pendant/sensors/attitude", "pendant/estimate", "pendant/control/wrench",
        "pendant/actuation/thrusts", "pendant/diagnostics/health"])
    c.check("the ground's pendant-record recorded the vehicle's loop and health messages over "
            "the link", all(written.values()), f"written {written}{missing}")
    phases = latency_by_phase(trace, marks, end_ns)
    for p in phases:
        log(f"vehicle latency, {p['phase']:<9} {p['seconds']:5.1f} s: {p['samples']} samples, "
            f"p50 {p['p50_us']} us, p99 {p['p99_us']} us, max {p['max_us']} us")
    summary = json.loads((plant / "plant.json").read_text())
    reports = thrust_reports(trace)
    if not args.bench and link_timeout_ns:
        n_before = disarmed_between(reports, armed_ns, cut_ns)
        c.check("the impaired link keeps the vehicle armed (heartbeats arrive)", n_before == 0,
                f"{n_before} thrust reports said disarmed before the cut")
        first = first_disarmed_after(reports, cut_ns)
        after = None if first is None else (first - cut_ns) / 1e6
        # Frames in flight at the cut still arrive (the impaired link delays them 50 ms), and the
        # report is esc_output's next period on a loaded host: 300 ms past the timeout at most.
        lo, hi = (link_timeout_ns - 1_000_000_000) / 1e6, (link_timeout_ns + 300_000_000) / 1e6
        c.check(f"the cut link disarms the vehicle after ground_link_timeout_ms "
                f"{args.ground_link_timeout_ms:g}", after is not None and lo <= after <= hi,
                f"first disarmed thrust report {after} ms after the cut (bound [{lo:g}, {hi:g}] "
                "ms)")
        live = live_after(reports, first) if first is not None else None
        c.check("it stays disarmed when the link is back, until an operator arms", live == 0,
                f"{live} thrust reports followed commands after the disarm")
    elif not args.bench:
        n = disarmed_between(reports, cut_ns, restored_ns)
        cut = next(p for p in phases if p["phase"] == "cut")
        c.check("a lost link does not disarm the vehicle", n == 0 and cut["samples"] > 0,
                f"{n} thrust reports said disarmed while the link was cut; "
                f"{cut['samples']} followed commands")
    if not args.bench:
        # Disarmed, the rotors stop and nothing holds the yaw: a residual rate drifts it (q3), so
        # the loop is judged up to the disarm (the cut, when the vehicle watches the link; else the
        # ground's disarm), not by plant_sim's settling over the whole run.
        end_ns, what = (cut_ns, "the cut") if link_timeout_ns else (disarm_ns, "the disarm")
        t_end = (end_ns - armed_ns) / 1e9
        settle = settled_before(plant / "timeseries.csv", t_end)
        c.check(f"the loop damps (every |q_i| < 0.01 rad from then to {what})",
                settle is not None, f"settling time {settle} s of {t_end:.1f} s to {what}; max "
                f"|q_i| {summary.get('max_abs_q_rad')}")
    link_stats = json.loads((out / "link.json").read_text()) if (out / "link.json").exists() else {}
    result = {"ok": c.ok, "checks": c.items, "phases": phases, "link": link_stats,
              "secure": args.secure, "dds": args.dds}
    (out / "result.json").write_text(json.dumps(result, indent=2))
    if args.bench:
        write_bench(args, phases, link_stats)
        return 0
    log(f"{'PASS' if c.ok else 'FAIL'} ({sum(i['ok'] for i in c.items)} of {len(c.items)} checks)")
    return 0 if c.ok else 1


def write_bench(args, phases, link_stats):
    commit = subprocess.run(["git", "-C", args.root, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    rows = [[p["phase"], round(p["seconds"], 1), p["samples"], p["p50_us"] and round(p["p50_us"]),
             p["p99_us"] and round(p["p99_us"]), p["max_us"] and round(p["max_us"])] for p in phases]
    doc = {"id": "multihost_latency",
           "title": "Vehicle loop latency with the ground link clean and impaired (10 % loss, 50 ms)",
           "command": "tests/security/multihost_test.py --root . --bin build/release/bin --out "
                      f"out/multihost --bench bench/results/multihost_latency.json"
                      + (" --secure" if args.secure else ""),
           "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "commit": commit,
           "host": host_text(), "uml": False,
           "tables": [{"caption": "attitude sample published -> esc_output's thrusts published "
                       "(vehicle CLOCK_MONOTONIC), per phase in run order (ABBA)",
                       "columns": ["ground link", "s", "samples", "p50 us", "p99 us", "max us"],
                       "rows": rows}],
           "notes": [f"dds {args.dds}, {'DDS Security on' if args.secure else 'no security'}; "
                     "the stack in one network namespace, pendantctl status and pendant-record "
                     "(every topic) on the ground in another, joined by veth pairs through "
                     "tests/security/lossy_link.py (user space: this kernel has no netem)",
                     f"link counters {json.dumps(link_stats)}",
                     f"uptime at the end: {subprocess.run(['uptime'], capture_output=True, text=True).stdout.strip()}"]}
    Path(args.bench).write_text(json.dumps(doc, indent=2) + "\n")
    log(f"wrote {args.bench}")


def host_text():
    model = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg()[0]
    return (f"{os.cpu_count()} cores, {model}, Linux {os.uname().release}, "
            f"load average {load:.1f} at the end")


if __name__ == "__main__":
    sys.exit(main())
