#!/usr/bin/python3
"""esc_output's hot-standby arbitration with stand-in controllers, asserted from the CAN frames
(run inside deploy/with-vcan). The light twin of failover_test.py (the closed loop): three small
processes instead of seven, so the figure means something on a loaded machine too.

A real esc_output (pt) gets commands from two `pendant_fault_injector --steady` processes, channel
0 (primary) and channel 1 (hot standby), which answer the same 500 Hz source samples. KILL_AT s
after arming the primary is killed with SIGKILL. Asserted:
  - the longest gap between non-zero RawCommands around the kill is within failover_window
    (5 ms) + one period (2 ms) + delivery, 10 ms (+ the scheduling allowance, README; the strict
    comparison is printed);
  - the standby keeps the thrust: the half second after the kill has no more all-zero commands
    than the half second before it (none on an idle machine; a starved guest zeroes now and
    then), and non-zero commands continue to the end;
  - esc_output's health: failovers >= 1, active_channel 1 at the end (timeouts reported).
  Gap bounds are max(10 ms + allowance, the longest gap in the second before the kill + 10 ms):
  the kill may not add more than the failover budget to what the machine does by itself.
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
from fault_common import Checklist, MS, ROOT, SLACK_NS  # noqa: E402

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
    env["PENDANT_CONFIG"] = str(ROOT / "deploy" / "config" / "pendant.yaml")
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
        tr, _ = canlog.raw_commands(dump.spool or dump_path, node=10)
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
    live = sum(not t.zero for t in canlog.between(transfers, t_kill - 1000 * MS, t_kill))
    figures["live_commands_in_the_second_before_kill"] = live
    check(live >= 250, f"the primary drove the bus before the kill: {live} non-zero commands in "
          "the second before it (500 at 500 Hz; fewer than 250: too starved to judge)")
    if live_from:
        window = canlog.between(transfers, live_from.t_ns, t_end)
        zeros = [t for t in window if t.zero]
        # Without the standby every command after the kill would be zero. A loaded guest also
        # zeroes now and then when a process is not scheduled for 20 ms, so the half second after
        # the kill may have no more zeros than the half second before it.
        z_before = sum(t.zero for t in canlog.between(transfers, t_kill - 500 * MS, t_kill))
        z_after = sum(t.zero for t in canlog.between(transfers, t_kill, t_kill + 500 * MS))
        figures.update({"zeros_before_kill": z_before, "zeros_after_kill": z_after,
                        "zeros_live": len(zeros)})
        check(z_after <= z_before + 1 and any(not t.zero for t in canlog.between(
              transfers, t_kill + 500 * MS, t_end)),
              f"the standby keeps the thrust: zero commands 0.5 s before / after the kill "
              f"{z_before} / {z_after} ({len(zeros)} of {len(window)} in the whole live run)")
        gap = canlog.longest_gap_ns(transfers, t_kill - 100 * MS, t_kill + 500 * MS,
                                    lambda t: not t.zero)
        base = canlog.longest_gap_ns(transfers, max(live_from.t_ns, t_kill - 1000 * MS),
                                     t_kill - 100 * MS, lambda t: not t.zero)
        figures.update({"failover_gap_ms": gap / MS, "baseline_longest_gap_ms": base / MS})
        check(gap <= max(GAP_NS + SLACK_NS, base + GAP_NS),
              f"longest gap between commands around the kill {gap / MS:.2f} ms (within 10 ms: "
              f"{'yes' if gap <= GAP_NS else 'NO'}; bound with allowance "
              f"{max(GAP_NS + SLACK_NS, base + GAP_NS) / MS:.0f} ms, or the machine's own "
              f"longest gap + 10 ms); longest in the second before {base / MS:.2f} ms")
    try:
        c = (json.loads(snap.read_text()) or {})["services"]["esc_output"]["counters"]
    except (OSError, ValueError, KeyError, TypeError):
        c = {}
    figures["esc_output_counters"] = c
    check(c.get("failovers", 0) >= 1, f"esc_output failovers = {c.get('failovers')}")
    print(f"note esc_output command timeouts = {c.get('timeouts')} (a starved guest; 0 on an idle "
          "machine)")
    check(c.get("active_channel") == 1, f"esc_output active_channel = {c.get('active_channel')}")
    (out / "standby.json").write_text(json.dumps({"figures": figures, "failures": failures,
                                                  "can_mode": os.environ.get("PENDANT_CAN_MODE")},
                                                 indent=2))
    print(json.dumps(figures, indent=2))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
