#!/usr/bin/python3
"""esc_output's watchdogs asserted from the CAN frames (run inside launch/with-bus), on the vehicle
configuration (deploy/config/pendant.yaml as it is: failsafe latches after 500 ms).

A real esc_output process (pt: 6 rotors) gets its wrench commands from pendant_fault_injector
(see fault_injector.cpp for the timeline), while candump -L records the bus and cangen adds
malformed frames and RawCommands from a foreign node (11). From esc_output's RawCommand transfers
(node 10) it asserts:
  - stale estimate: the first all-zero command comes at most 20 ms after the source sample's age
    passed max_source_age (20 ms), and not before the stream went stale: no zero between the
    last fresh command and that deadline (a zero there would be the command watchdog of a starved
    injector: when the injector reports late periods there, the test exits 77, too slow to judge);
  - the stale fault lasted 0.8 s > latch_after (0.5 s): fresh commands do not bring thrust back;
    only the explicit arm does;
  - NaN and +Inf commands: an all-zero command within 20 ms of the bad command, nothing non-zero
    until the explicit arm, non-zero again after it;
  - zero after the final disarm; esc_output survives the noise and stops cleanly (status 0);
  - its health counters saw both non-finite commands, the failsafe latches and the malformed frames.
Timing bounds are strict natively; inside a guest they add its scheduling allowance (40 ms),
printed beside each figure. Prints the measured delays and writes them to OUT/esc_watchdog.json.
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
from fault_common import SKIP, Checklist, MS, allowance_ns, bound_text  # noqa: E402
from pendant_launch import config  # noqa: E402

WATCHDOG_NS = 20 * MS  # the issue: zero thrust within 20 ms
# The pass/fail bound adds the harness's scheduling allowance (0 natively, the guest's inside it);
# the figure is always printed against the strict 20 ms; the logic's own bound is asserted without
# any allowance by core/actuation's unit tests.
WATCHDOG_BOUND_NS = WATCHDOG_NS + allowance_ns()
REARM_BOUND_NS = 300 * MS    # an arm command is acted on at the next command (2 ms) + DDS delivery


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--config", default=str(config.VEHICLE), help="default: the vehicle's")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    binp = Path(args.bin)
    env = dict(os.environ)
    env.setdefault("PENDANT_DOMAIN", "151")
    env["PENDANT_CONFIG"] = str(args.config)
    env.setdefault("PENDANT_FASTDDS_TRANSPORT", "udp")

    dump_path = out / "candump.log"
    dump = canlog.Capture(dump_path)
    esc_log = open(out / "esc_output.log", "w")
    esc = subprocess.Popen([str(binp / "esc_output"), "--platform", "pt", "--can", "vcan0"],
                           env=env, stdout=esc_log, stderr=subprocess.STDOUT)
    # Bounded noise for the whole timeline: random extended frames, and RawCommand / esc.Status ids
    # of a foreign node 11 with random payloads (bad tails, toggles, CRCs).
    noise = subprocess.Popen(
        "timeout 30 cangen vcan0 -e -g 20 -n 400 -i & "
        "timeout 30 cangen vcan0 -e -I 1004060B -g 20 -n 400 -i & "
        "timeout 30 cangen vcan0 -e -I 10040A0B -L 8 -g 30 -n 250 -i & wait",
        shell=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    events_path = out / "events.json"
    inj = subprocess.run([str(binp / "pendant_fault_injector"), "--out", str(events_path)],
                         env=env, timeout=60)
    snap = out / "services.json"
    subprocess.run([str(binp / "pendantctl"), "snapshot", "--out", str(snap), "--listen", "1.0"],
                   env=env, timeout=30, check=False)
    time.sleep(0.2)
    esc.send_signal(signal.SIGTERM)
    esc_status = esc.wait(timeout=20)
    try:
        os.killpg(noise.pid, signal.SIGTERM)  # the noise generators are this test's own group
    except ProcessLookupError:
        pass
    time.sleep(0.1)
    dump.stop()

    check = Checklist()
    failures = check.failures

    check(inj.returncode == 0, f"fault injector finished (status {inj.returncode})")
    if inj.returncode != 0:
        return 1
    inj_report = json.loads(events_path.read_text())
    ev = {e["name"]: e["real_ns"] for e in inj_report["events"]}
    print(f"injector: {inj_report['commands']} commands, {inj_report['late_periods']} periods "
          "it was scheduled too late to keep (a loaded machine)")
    transfers, errors = canlog.raw_commands(dump_path, node=10)
    foreign, _ = canlog.raw_commands(dump_path, node=11)
    print(f"{len(transfers)} RawCommand transfers from esc_output (node 10), {errors} frame errors; "
          f"{len(foreign)} complete foreign ones (node 11)")
    # Frames candump itself missed (a starved capture) show as errors; esc_output's own drops are
    # counted in its tx_dropped counter, checked below.
    check(errors <= max(2, len(transfers) // 50),
          f"esc_output's frames reassemble (tail bits, toggles): {errors} capture errors")
    check(all(t.rotors == 6 for t in transfers), "every command has 6 rotors (pt)")
    figures = {}

    live = canlog.between(transfers, ev["arm"] + 100 * MS, ev["stale_begin"])
    zeros = sum(t.zero for t in live)
    # A zero here is the command watchdog doing its job when the injector itself was starved for
    # more than 20 ms (see late_periods); it is reported, not a failure.
    check(len(live) - zeros > 20, f"armed with good commands: {len(live) - zeros} non-zero "
          f"commands ({zeros} zero while the injector was late)")

    # Stale estimate: nothing zero while the stream is still fresh, then zero within the bound.
    early = [t for t in canlog.between(transfers, ev["stale_begin"], ev["stale_deadline"])
             if t.zero]
    figures["zeros_before_stale_deadline"] = len(early)
    if early and inj_report["late_periods"]:
        print(f"SKIP: {len(early)} zero command(s) before the staleness deadline while the injector "
              f"was {inj_report['late_periods']} periods late: the command watchdog of a starved "
              f"machine, too slow to judge the staleness timing (load {os.getloadavg()[0]:.1f})")
        return SKIP
    check(not early, f"stale: no zero before the source sample turned 20 ms old: {len(early)} found")
    z = canlog.first(transfers, ev["stale_deadline"], lambda t: t.zero)
    check(z is not None, "a zero command after the estimate went stale")
    if z:
        d = z.t_ns - ev["stale_deadline"]
        figures["stale_zero_after_deadline_ms"] = d / MS
        figures["stale_zero_after_last_fresh_sample_ms"] = (d + 20 * MS) / MS
        check(d <= WATCHDOG_BOUND_NS, "stale: zero after the source sample turned 20 ms old "
              + bound_text(WATCHDOG_NS, WATCHDOG_BOUND_NS - WATCHDOG_NS, d))
        # Latched from that zero on.
        nz = [t for t in canlog.between(transfers, z.t_ns, ev["rearm"]) if not t.zero]
        check(not nz, f"stale -> latched: no non-zero command until the explicit arm "
              f"(fresh commands for 0.4 s before it): {len(nz)} found")
    back = canlog.first(transfers, ev["rearm"], lambda t: not t.zero)
    check(back is not None and back.t_ns - ev["rearm"] <= REARM_BOUND_NS,
          "explicit arm brings the thrust back" +
          (f" after {(back.t_ns - ev['rearm']) / MS:.1f} ms" if back else ""))
    if back:
        figures["rearm_to_thrust_ms"] = (back.t_ns - ev["rearm"]) / MS

    # Non-finite commands.
    for name, rearm_name in (("nan", "rearm2"), ("inf", "end")):
        z = canlog.first(transfers, ev[name], lambda t: t.zero)
        check(z is not None, f"{name}: a zero command after it")
        if not z:
            continue
        d = z.t_ns - ev[name]
        figures[f"{name}_zero_ms"] = d / MS
        check(d <= WATCHDOG_BOUND_NS, f"{name}: zero after the command was published "
              + bound_text(WATCHDOG_NS, WATCHDOG_BOUND_NS - WATCHDOG_NS, d))
        nz = [t for t in canlog.between(transfers, z.t_ns, ev[rearm_name]) if not t.zero]
        check(not nz, f"{name}: latched, no non-zero command until the next arm/disarm: "
              f"{len(nz)} found")
    back = canlog.first(transfers, ev["rearm2"], lambda t: not t.zero)
    check(back is not None and back.t_ns < ev["inf"], "arm after the NaN brings the thrust back")

    tail = canlog.between(transfers, ev["end"] + 50 * MS, 1 << 62)
    check(not any(not t.zero for t in tail), f"disarmed at the end: {len(tail)} zero keepalives")
    gap = canlog.longest_gap_ns(transfers, ev["arm"] + 100 * MS, ev["end"])
    figures["longest_gap_between_commands_ms"] = gap / MS
    print(f"longest gap between esc_output commands while running: {gap / MS:.1f} ms "
          f"(keepalive 10 ms while zero)")

    check(esc_status == 0, f"esc_output stopped cleanly on SIGTERM (status {esc_status})")
    try:
        c = json.loads(snap.read_text())["services"]["esc_output"]["counters"]
        figures["esc_output_counters"] = c
        check(c.get("non_finite", 0) >= 2, f"health: non_finite = {c.get('non_finite')}")
        check(c.get("failsafe", 0) >= 3, f"health: failsafe entries = {c.get('failsafe')}")
        check(c.get("tx_dropped", 1) == 0, f"health: tx_dropped = {c.get('tx_dropped')}")
        check(c.get("malformed_rx", 0) > 0, f"health: malformed_rx = {c.get('malformed_rx')} "
              "(the foreign node's garbage was seen and counted)")
    except (OSError, ValueError, KeyError) as e:
        check(False, f"health snapshot of esc_output readable ({e})")

    figures["injector_late_periods"] = inj_report["late_periods"]
    figures["injector_commands"] = inj_report["commands"]
    (out / "esc_watchdog.json").write_text(json.dumps({"figures": figures,
                                                       "can_mode": os.environ.get("PENDANT_CAN_MODE"),
                                                       "failures": failures}, indent=2))
    print(json.dumps(figures, indent=2))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
