#!/usr/bin/python3
"""esc_output's hot-standby arbitration with stand-in controllers, asserted from the CAN frames
(run inside launch/with-bus: a vcan0 natively or in the guest). The light twin of failover_test.py
(the closed loop): three small processes instead of seven.

A real esc_output (pt) gets commands from two `pendant_fault_injector --steady` processes, channel
0 (primary) and channel 1 (hot standby), which answer the same 500 Hz source samples. KILL_AT s
after arming the primary is killed with SIGKILL.

First the machine is measured: in the second before the kill the primary must have put 400 of its
500 commands on the bus, none of them zero, with no gap longer than 10 ms (+ the allowance below);
otherwise this host (or guest) is too slow to judge a 10 ms claim and the test exits 77 (skipped)
with the figures. Then, asserted:
  - the longest gap between non-zero RawCommands around the kill <= 10 ms (failover_window 5 ms +
    one period 2 ms + delivery): strictly natively; inside a guest its scheduling allowance (40 ms)
    is added and printed beside the figure;
  - the standby keeps the thrust: no all-zero command from the kill to the end (so no watchdog
    timeout there: it would zero them), and non-zero commands continue to the end;
  - esc_output's health: failovers >= 1, active_channel 1 at the end (its whole-run timeouts
    counter is printed).
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools" / "canlog"))
import canlog  # noqa: E402
from fault_common import (SKIP, Checklist, MS, allowance_ns, bound_text)  # noqa: E402
from pendant_launch import config  # noqa: E402

GAP_NS = 10 * MS


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--kill-at", type=float, default=2.0)
    ap.add_argument("--duration", type=float, default=4.0)
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    binp = Path(args.bin)
    env = dict(os.environ)
    env.setdefault("PENDANT_DOMAIN", "157")
    env["PENDANT_CONFIG"] = str(config.write(out))  # the simulation's configuration
    env.setdefault("PENDANT_FASTDDS_TRANSPORT", "udp")
    check = Checklist()
    failures = check.failures

    dump_path = out / "candump.log"
    dump = canlog.Capture(dump_path)
    esc = subprocess.Popen([str(binp / "esc_output"), "--platform", "pt", "--can", "vcan0"],
                           env=env, stdout=open(out / "esc_output.log", "w"),
                           stderr=subprocess.STDOUT)
    inj = str(binp / "pendant_fault_injector")
    total = args.duration + 15.0  # discovery on a slow guest comes first
    ctl = [subprocess.Popen([inj, "--steady", "--channel", str(c), "--duration", str(total)],
                            env=env) for c in (0, 1)]
    armer = subprocess.Popen([inj, "--arm-server"], env=env, stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True)
    time.sleep(1.0)
    armer.stdin.write("arm\n")
    armer.stdin.flush()
    reply = armer.stdout.readline().split()
    t_arm = int(reply[1]) if reply and reply[0] == "done" else time.time_ns()
    # Wait until commands reach the bus (discovery is slow on a loaded guest), then run KILL_AT s.
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        tr, _ = canlog.raw_commands(dump.spool, node=10)
        if any(not t.zero for t in tr):
            break
        time.sleep(0.2)
    time.sleep(args.kill_at)
    t_kill = time.time_ns()
    ctl[0].send_signal(signal.SIGKILL)  # the primary, this test's own child, by its id
    ctl[0].wait()
    time.sleep(args.duration - args.kill_at)
    t_end = time.time_ns()
    snap = out / "services.json"
    subprocess.run([str(binp / "pendantctl"), "snapshot", "--out", str(snap), "--listen", "1.0"],
                   env=env, timeout=60, check=False)
    for p in (ctl[1], esc):
        p.send_signal(signal.SIGTERM)
    armer.stdin.close()
    for p in (ctl[1], esc, armer):
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
    time.sleep(0.2)
    dump.stop()

    transfers, errors = canlog.raw_commands(dump_path, node=10)
    print(f"{len(transfers)} RawCommand transfers from esc_output, {errors} capture errors")
    live_from = canlog.first(transfers, t_arm, lambda t: not t.zero)
    check(live_from is not None and live_from.t_ns < t_kill, "commands follow the primary after arming")
    figures = {}
    allowance = allowance_ns()
    live = sum(not t.zero for t in canlog.between(transfers, t_kill - 1000 * MS, t_kill))
    z_before = sum(t.zero for t in canlog.between(transfers, t_kill - 1000 * MS, t_kill))
    base = canlog.longest_gap_ns(transfers, t_kill - 1000 * MS, t_kill - 100 * MS,
                                 lambda t: not t.zero)
    figures.update({"live_commands_in_the_second_before_kill": live, "zeros_before_kill": z_before,
                    "baseline_longest_gap_ms": base / MS, "allowance_ms": allowance / MS})
    if live < 400 or z_before or base > GAP_NS + allowance:
        print(f"SKIP: this machine cannot judge a {GAP_NS / MS:g} ms failover: in the second "
              f"before the kill {live} non-zero commands (500 at 500 Hz), {z_before} zero ones, "
              f"longest gap {base / MS:.1f} ms (load {os.getloadavg()[0]:.1f})")
        print(json.dumps(figures, indent=2))
        return SKIP
    zeros = [t for t in canlog.between(transfers, t_kill, t_end) if t.zero]
    figures["zeros_after_kill"] = len(zeros)
    check(not zeros and any(not t.zero for t in canlog.between(transfers, t_kill + 500 * MS,
                                                                 t_end)),
          f"the standby keeps the thrust: {len(zeros)} all-zero commands from the kill to the end")
    gap = canlog.longest_gap_ns(transfers, t_kill - 100 * MS, t_kill + 500 * MS,
                                lambda t: not t.zero)
    figures["failover_gap_ms"] = gap / MS
    check(gap <= GAP_NS + allowance, "longest gap between non-zero commands around the kill "
          + bound_text(GAP_NS, allowance, gap) + f"; longest in the second before {base / MS:.2f} ms")
    try:
        c = (json.loads(snap.read_text()) or {})["services"]["esc_output"]["counters"]
    except (OSError, ValueError, KeyError, TypeError):
        c = {}
    figures["esc_output_counters"] = c
    check(c.get("failovers", 0) >= 1, f"esc_output failovers = {c.get('failovers')}")
    # A watchdog timeout after the kill zeroes the commands: the zero check above is that claim.
    # The counter covers the whole run (the start, the snapshot's second after the end) and is
    # printed.
    print(f"info esc_output command timeouts over the whole run = {c.get('timeouts')}")
    check(c.get("active_channel") == 1, f"esc_output active_channel = {c.get('active_channel')}")
    (out / "standby.json").write_text(json.dumps({"figures": figures, "failures": failures,
                                                  "can_mode": os.environ.get("PENDANT_CAN_MODE")},
                                                 indent=2))
    print(json.dumps(figures, indent=2))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
