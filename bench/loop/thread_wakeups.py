#!/usr/bin/env python3
"""Where the services' CPU goes, per thread: context switches and CPU of every thread of the four
services during the 500 Hz loop with the real-time profile (`pendant latency --bus none
--realtime`), on Cyclone DDS, on Fast DDS, and on Fast DDS with the deadline QoS taken out of its
profiles (a lab variant of deploy/dds written into the run's folder, never used by the product),
in the order A B C C B A. Each run: wait until the four services exist, let the loop settle, read
/proc/PID/task/*/{status,stat} twice --window seconds apart. Writes
bench/results/thread_wakeups.json.

    bench/loop/thread_wakeups.py [--window 10] [--settle 12] [--bin DIR] [--result FILE]
"""
import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench" / "delay"))
import common  # noqa: E402  (host line, commit, the results schema)

PYTHON = "/usr/bin/python3" if Path("/usr/bin/python3").exists() else sys.executable
SERVICES = ["imu_ingest", "estimator", "controller", "esc_output"]
ARMS = {"cyclonedds": ("cyclonedds", False), "fastdds": ("fastdds", False),
        "fastdds_no_deadline": ("fastdds", True)}
LABEL = {"cyclonedds": "Cyclone DDS", "fastdds": "Fast DDS",
         "fastdds_no_deadline": "Fast DDS, no deadline QoS"}
TICK = os.sysconf("SC_CLK_TCK")


def qos_without_deadlines(out):
    """deploy/dds copied with every <deadline> element removed from the Fast DDS profiles."""
    d = out / "qos_no_deadline"
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(ROOT / "deploy" / "dds", d)
    f = d / "fastdds_profiles.xml"
    f.write_text(re.sub(r"\s*<deadline>.*?</deadline>", "", f.read_text(), flags=re.S))
    return d


def pid_of(name):
    r = subprocess.run(["pgrep", "-x", name], capture_output=True, text=True)
    return int(r.stdout.split()[0]) if r.stdout.split() else None


def threads(pid):
    """{tid: (name, context switches, CPU ticks)} of one process."""
    out = {}
    for t in Path(f"/proc/{pid}/task").iterdir():
        try:
            status = (t / "status").read_text()
            stat = (t / "stat").read_text()
            name = (t / "comm").read_text().strip()
        except OSError:
            continue
        switches = sum(int(m) for m in re.findall(r"(?:non)?voluntary_ctxt_switches:\s+(\d+)",
                                                  status))
        fields = stat[stat.rindex(")") + 2:].split()  # after "pid (comm) "
        out[int(t.name)] = (name, switches, int(fields[11]) + int(fields[12]))  # utime + stime
    return out


def role(x, service):
    """The main thread, a named vendor thread (Cyclone's recvUC, tev), or an unnamed one (Fast
    DDS 2.9 names none) by where it sleeps."""
    if x["main"]:
        return "main"
    return x["name"] if x["name"] != service else f"unnamed, sleeps in {x['waits_in']}"


def one_run(args, arm, out):
    vendor, no_deadline = ARMS[arm]
    env = dict(os.environ, PYTHONPATH=str(ROOT / "launch"))
    if no_deadline:
        env["PENDANT_QOS_DIR"] = str(qos_without_deadlines(out))
    cmd = [PYTHON, "-m", "pendant_launch", "latency", "--bus", "none", "--dds", vendor, "--realtime",
           "--no-record", "--duration", str(args.settle + args.window + 10), "--bin", args.bin,
           "--out", str(out / "run")]
    print(f"== {arm}: {common.uptime()}", flush=True)
    p = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL)
    pids = {}
    deadline = time.monotonic() + 120
    while len(pids) < len(SERVICES) and time.monotonic() < deadline and p.poll() is None:
        pids = {s: pid_of(s) for s in SERVICES}
        pids = {s: v for s, v in pids.items() if v}
        time.sleep(0.2)
    time.sleep(args.settle)
    before = {s: threads(pid) for s, pid in pids.items()}
    # Where each thread sleeps (the kernel's wait channel, sampled): names the unnamed ones.
    waits = {}
    end = time.monotonic() + args.window
    while time.monotonic() < end:
        for pid in pids.values():
            for t in Path(f"/proc/{pid}/task").iterdir():
                try:
                    w = (t / "wchan").read_text().strip()
                except OSError:
                    continue
                if w and w != "0":
                    waits.setdefault(int(t.name), {}).setdefault(w, 0)
                    waits[int(t.name)][w] += 1
        time.sleep(0.25)
    after = {s: threads(pid) for s, pid in pids.items()}
    p.wait()
    result = {}
    for s, pid in pids.items():
        rows = []
        for tid, (name, sw, cpu) in after[s].items():
            if tid not in before[s]:
                continue
            wait = max(waits.get(tid, {"?": 0}).items(), key=lambda kv: kv[1])[0]
            rows.append({"tid": tid, "main": tid == pid, "name": name, "waits_in": wait,
                         "switches_per_s": (sw - before[s][tid][1]) / args.window,
                         "cpu_percent": 100.0 * (cpu - before[s][tid][2]) / TICK / args.window})
        rows.sort(key=lambda r: -r["switches_per_s"])
        result[s] = rows
    try:
        latency = json.loads((out / "run" / "latency.json").read_text())
    except (OSError, ValueError):
        latency = {}
    return {"threads": result, "p50_us": latency.get("p50_us"), "lost": latency.get("lost")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(ROOT / "build" / "release" / "bin"))
    ap.add_argument("--window", type=float, default=10.0, help="s between the two readings")
    ap.add_argument("--settle", type=float, default=12.0,
                    help="s after the services exist before the first reading (past the arm)")
    ap.add_argument("--out", default=str(ROOT / "out" / "bench_thread_wakeups"))
    ap.add_argument("--result", default=str(ROOT / "bench" / "results" / "thread_wakeups.json"))
    args = ap.parse_args()
    os.environ.setdefault("PENDANT_DOMAIN", "207")  # and 208 for ddsperf
    order = ["cyclonedds", "fastdds", "fastdds_no_deadline"]
    order = order + order[::-1]
    runs = {a: [] for a in ARMS}
    for i, arm in enumerate(order):
        out = Path(args.out) / f"{i}-{arm}"
        out.mkdir(parents=True, exist_ok=True)
        r = one_run(args, arm, out)
        runs[arm].append(r)
        for s, rows in r["threads"].items():
            busy = [x for x in rows if x["switches_per_s"] >= 50 or x["cpu_percent"] >= 0.5]
            print(f"{arm:<20} {s:<11} " + "; ".join(
                f"{role(x, s)} {x['switches_per_s']:.0f}/s "
                f"{x['cpu_percent']:.1f}%" for x in busy), flush=True)

    def med(values):
        values = [v for v in values if v is not None]
        return round(statistics.median(values), 1) if values else None

    totals, per_thread = [], []
    for arm in ARMS:
        rs = runs[arm]
        sw = med([sum(x["switches_per_s"] for s in r["threads"].values() for x in s) for r in rs])
        cpu = med([sum(x["cpu_percent"] for s in r["threads"].values() for x in s) for r in rs])
        totals.append([LABEL[arm], round(sw) if sw is not None else None, cpu,
                       med([r["p50_us"] for r in rs]), sum(r["lost"] or 0 for r in rs)])
        for s in SERVICES:
            # Each busy thread by its role, figures the median over the arm's runs.
            by_role = {}
            for r in rs:
                for x in r["threads"].get(s, []):
                    if x["switches_per_s"] >= 50 or x["cpu_percent"] >= 0.5:
                        by_role.setdefault(role(x, s), []).append(x)
            busy = sorted(by_role.items(), key=lambda kv: -med([x["switches_per_s"]
                                                               for x in kv[1]]))
            per_thread.append([LABEL[arm], s, "; ".join(
                f"{name}: {round(med([x['switches_per_s'] for x in xs]))} / "
                f"{med([x['cpu_percent'] for x in xs])}" for name, xs in busy),
                med([sum(x["cpu_percent"] for x in r["threads"].get(s, [])) for r in rs])])
    # The comparisons the tables hold, computed: Fast DDS against Cyclone DDS, and the unnamed
    # futex-sleeping Fast DDS thread (its timed-event thread) with and without deadlines.
    def futex_switches(arm):
        per_run = [sum(x["switches_per_s"] for rows in r["threads"].values() for x in rows
                       if not x["main"] and x["waits_in"].startswith("futex")) for r in runs[arm]]
        return med(per_run)

    t = {row[0]: row for row in totals}
    cy, fa, nd = (t[LABEL[a]] for a in ("cyclonedds", "fastdds", "fastdds_no_deadline"))
    computed = [
        f"Fast DDS against Cyclone DDS: {fa[2] / cy[2]:.1f} x the CPU and {fa[1] / cy[1]:.1f} x "
        "the context switches. Without the deadline QoS the Fast DDS services' futex-sleeping "
        f"threads switched {futex_switches('fastdds_no_deadline'):.0f} times /s instead of "
        f"{futex_switches('fastdds'):.0f} (all four services), and the services used "
        f"{nd[2]:.1f} % CPU instead of {fa[2]:.1f} %."]
    (Path(args.out) / "runs.json").write_text(json.dumps(runs, indent=1))
    common.write_result(
        args.result, Path(args.result).stem,
        "Where the services' CPU goes: context switches and CPU per thread (500 Hz, real-time "
        "profile, DDS only, natively)",
        f"bench/loop/thread_wakeups.py --window {args.window:g} --settle {args.settle:g}",
        [{"caption": f"The four services together, over {args.window:g} s of the armed loop "
                     "(median of two runs each)",
          "columns": ["vendor", "context switches /s", "CPU % of one core", "loop p50 us",
                      "lost"],
          "rows": totals},
         {"caption": "Per service, each thread with at least 50 context switches /s or 0.5 % "
                     "CPU: switches /s / CPU %, busiest first; main is the service's loop thread. "
                     "Then the service's CPU % in all",
          "columns": ["vendor", "service", "threads: switches /s / CPU %", "CPU % all"],
          "rows": per_thread}],
        computed + [
            f"Order {', '.join(order)}; each figure is the median of the arm's two runs. Threads "
            "from /proc/PID/task: voluntary + involuntary context switches, utime + stime; "
            "'sleeps in': the thread's most frequent kernel wait channel (/proc/TID/wchan).",
         "Fast DDS, no deadline QoS: deploy/dds with every <deadline> removed from "
         "fastdds_profiles.xml, through PENDANT_QOS_DIR, for this measurement only (the "
         "product's profiles keep their deadlines: idl/ and deploy/dds/README.md).",
         common.uptime()], uml=False)


if __name__ == "__main__":
    main()
