#!/usr/bin/env python3
"""pendant-composed's start and stop (services/composed/README.md), on DDS only (esc_output
--can none), each case one process on the domain of $PENDANT_DOMAIN:

- a configuration error in one node (an unknown key under services.<node>, which every service
  refuses) fails the start: exit status 2, "<node>: error: ..." naming the key, and no node active
  (none is activated before all are configured); the failing node second (controller: the one
  configured before it is shut down, the later ones never configured) and last (imu_ingest);
- the shipped configuration: all four report active, and SIGTERM stops them all with status 0;
- real time per thread: with services.<node>.realtime.fifo_priority set for each node, every node's
  thread runs SCHED_FIFO at its own node's priority (four nodes, four priorities in one process);
  left out, with the reason, where the process may not set SCHED_FIFO (no CAP_SYS_NICE);
- command-line refusals with status 2: a service that does not exist, two DDS vendors, two nodes
  with one name.

  composed_start_test.py --bin BUILD/bin --config deploy/config/pendant.yaml --out DIR
"""
import argparse
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

NODES = ["esc_output --can none", "controller", "estimator", "imu_ingest"]
ACTIVE = re.compile(r"^(\w+): active on ", re.M)
failures = []


def check(name, ok, detail):
    print(f"[composed_start_test] {'PASS' if ok else 'FAIL'} {name}: {detail}", flush=True)
    if not ok:
        failures.append(name)


def composed(args, nodes, config, extra=(), timeout=60):
    argv = [str(Path(args.bin) / "pendant-composed"), *extra]
    for n in nodes:
        argv += ["--node", n]
    env = dict(os.environ, PENDANT_CONFIG=str(config))
    t0 = time.monotonic()
    r = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=timeout,
                       stdin=subprocess.DEVNULL)
    return r.returncode, r.stderr, time.monotonic() - t0


def bad_config(args, out, node):
    doc = yaml.safe_load(Path(args.config).read_text())
    doc.setdefault("services", {}).setdefault(node, {})["no_such_key"] = 1
    path = out / f"bad_{node}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def case_config_error(args, out, node):
    code, err, wall = composed(args, NODES, bad_config(args, out, node))
    (out / f"config_error_{node}.log").write_text(err)
    check(f"{node} config error: exit status 2", code == 2, f"status {code} after {wall:.1f} s")
    named = [line for line in err.splitlines() if line.startswith(f"{node}: error: ")]
    check(f"{node} config error: the node is named", bool(named) and "no_such_key" in named[0],
          named[0] if named else f"no '{node}: error:' line in: {err.strip()[-400:]}")
    others = [line for line in err.splitlines() if ": error: " in line and line not in named]
    check(f"{node} config error: no other node failed", not others, str(others))
    active = ACTIVE.findall(err)
    check(f"{node} config error: no node activated", not active, f"active: {active}")


def case_start_stop(args, out):
    argv = [str(Path(args.bin) / "pendant-composed")]
    for n in NODES:
        argv += ["--node", n]
    log = out / "start_stop.log"
    with open(log, "w") as f:
        p = subprocess.Popen(argv, env=dict(os.environ, PENDANT_CONFIG=str(args.config)),
                             stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and p.poll() is None:
            if len(ACTIVE.findall(log.read_text())) == len(NODES):
                break
            time.sleep(0.1)
        active = sorted(ACTIVE.findall(log.read_text()))
        check("all four nodes active", active == sorted(n.split()[0] for n in NODES),
              f"active: {active}")
        p.send_signal(signal.SIGTERM)
        code = p.wait(15)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    check("SIGTERM stops every node: exit status 0", code == 0, f"status {code} ({log})")


PRIORITIES = {"esc_output": 85, "controller": 80, "estimator": 75, "imu_ingest": 70}


def case_realtime(args, out):
    doc = yaml.safe_load(Path(args.config).read_text())
    for node, prio in PRIORITIES.items():
        doc.setdefault("services", {}).setdefault(node, {})["realtime"] = {"fifo_priority": prio}
    config = out / "realtime.yaml"
    config.write_text(yaml.safe_dump(doc))
    argv = [str(Path(args.bin) / "pendant-composed")]
    for n in NODES:
        argv += ["--node", n]
    log = out / "realtime.log"
    with open(log, "w") as f:
        p = subprocess.Popen(argv, env=dict(os.environ, PENDANT_CONFIG=str(config)), stdout=f,
                             stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and p.poll() is None and \
                len(ACTIVE.findall(log.read_text())) < len(NODES):
            time.sleep(0.1)
        text = log.read_text()
        if "real-time setup: SCHED_FIFO" in text:
            print("[composed_start_test] real time per thread left out: this process may not set "
                  "SCHED_FIFO (" + text[text.index("real-time setup"):].splitlines()[0] + ")")
            return
        seen = {}
        for task in Path(f"/proc/{p.pid}/task").iterdir():
            name = (task / "comm").read_text().strip()
            if name in PRIORITIES:
                tid = int(task.name)
                seen[name] = (os.sched_getscheduler(tid) == os.SCHED_FIFO,
                              os.sched_getparam(tid).sched_priority)
        check("each node's thread at its own SCHED_FIFO priority",
              seen == {n: (True, prio) for n, prio in PRIORITIES.items()},
              f"(SCHED_FIFO, priority) per node thread: {seen}")
        p.send_signal(signal.SIGTERM)
        p.wait(15)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()


def case_refusals(args, out):
    cfg, errs = args.config, []
    code, err, _ = composed(args, ["no_such_service"], cfg)
    errs.append(err)
    check("unknown service refused", code == 2 and "no service 'no_such_service'" in err,
          f"status {code}: {err.strip()[-200:]}")
    code, err, _ = composed(args, ["controller --dds fastdds", "estimator --dds cyclonedds"], cfg)
    errs.append(err)
    check("two DDS vendors refused", code == 2 and "one DDS vendor per process" in err,
          f"status {code}: {err.strip()[-200:]}")
    code, err, _ = composed(args, ["controller", "controller"], cfg)
    errs.append(err)
    check("two nodes with one name refused", code == 2 and "two nodes named 'controller'" in err,
          f"status {code}: {err.strip()[-200:]}")
    check("no node activated by a refused command line", not any(ACTIVE.findall(e) for e in errs),
          f"{len(errs)} refusals")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    os.environ.pop("PENDANT_DDS", None)  # the default vendor, Cyclone DDS, unless a node says
    case_config_error(args, out, "controller")
    case_config_error(args, out, "imu_ingest")
    case_start_stop(args, out)
    case_realtime(args, out)
    case_refusals(args, out)
    print(f"[composed_start_test] {'FAILED: ' + ', '.join(failures) if failures else 'PASSED'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
