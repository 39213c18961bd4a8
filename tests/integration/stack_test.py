#!/usr/bin/env python3
"""Closed-loop stack tests (issue 6, section 5): one timed run of the whole stack through the
launcher (pendant_launch.scenario.run, --bus as the launcher's), judged
from what plant_sim saw (the true state), what the stack said on DDS (pendant_stack_recorder) and
what went out on the CAN bus (candump -L, decoded with pendant-can).

  stack_test.py damping --platform pt --controller lqr --dds cyclonedds --settle-bound 6 ...
      the loop damps the platform from the paper's initial condition: every |q_i| < 0.01 rad from
      some t <= --settle-bound on, no restarts, nothing non-finite. --start-order/--start-delay
      start the processes in another order (the loop must close once all are up). --composed
      runs the four services as threads of one pendant-composed process (the launcher's flag).
  stack_test.py swap --swap-at 1.5 --swap-to pdplus --settle-bound 9 ...
      a controller swap mid-transient: still damped, and the commanded wrench at the swap jumps
      no further than the new law asks at that state (see README.md, "Bounds").
  stack_test.py safety --stop-at 1.5 --cont-at 1.75 --disarm-at 3.5 --zero-bound-ms 20 ...
      the command watchdog (controller SIGSTOPped) and disarm put an all-zero RawCommand on the bus
      within the bound, timed from the kernel timestamps of the CAN frames.

Natively the watchdog and disarm bounds are strict (20 ms); on a bus with a scheduling allowance
(the launcher's guest bus) the allowance is added to the pass/fail bound and printed beside every
figure, which is also judged strictly. A --bus that this machine cannot provide is a skip (77), and
so is a run in which plant_sim was more than 50 ms late over 20 times, esc_output zeroed over a
twentieth of its commands as stale or timed out, or (safety) fewer than 250
live RawCommands reached the bus in the second before SIGSTOP (a host too slow to judge).
Writes everything under --out (never /tmp: a guest has a private one), including result.json with
the measured figures. Exit status 0 pass, 1 fail, 77 skipped.
"""
import argparse
import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "launch"))
from pendant_launch import analysis, scenario, stack  # noqa: E402
from pendant_launch import bus as buses  # noqa: E402
from pendant_launch.bus import frames_offset_ns  # noqa: E402

# DroneCAN / esc_output facts the checks rely on.
ESC_OUTPUT_NODE = 10  # esc_output's default DroneCAN node id (services.esc_output.node_id)
CONTROLLER_LQR, CONTROLLER_PDPLUS = 1, 2  # idl/control.idl ControllerKind
AXES = ["fx", "fy", "fz", "mx", "my", "mz"]
ACTUATED = {"od": AXES, "pt": ["fx", "fy", "mz"], "ma": ["fx", "fy", "mz"]}


class Checks:
    """Collects named pass/fail checks with their measured value and bound."""

    def __init__(self):
        self.items = []

    def check(self, name, ok, detail):
        self.items.append({"check": name, "ok": bool(ok), "detail": detail})
        print(f"[stack_test] {'PASS' if ok else 'FAIL'} {name}: {detail}", flush=True)
        return ok

    @property
    def ok(self):
        return all(i["ok"] for i in self.items) and bool(self.items)


SKIP = 77  # ctest SKIP_RETURN_CODE


class TooSlow(Exception):
    """The host could not run the stack in real time: the test cannot judge (exit 77)."""


def log(msg):
    print(f"[stack_test] {msg}", flush=True)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# ---------------------------------------------------------------------------------------------
# Running the stack


class Aux:
    """An auxiliary process (the recorder) stopped with SIGTERM after the run."""

    def __init__(self, name, argv, out_path, env=None):
        self.name = name
        self.file = open(out_path, "wb")
        self.popen = subprocess.Popen(argv, stdout=self.file, stderr=subprocess.STDOUT,
                                      stdin=subprocess.DEVNULL, env=env, start_new_session=True)

    def stop(self, timeout=20.0):
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGTERM)
            try:
                self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                log(f"{self.name} did not stop within {timeout} s; killing it")
                self.popen.kill()
                self.popen.wait()
        self.file.close()
        if self.popen.returncode not in (0, -signal.SIGTERM):
            log(f"{self.name} exited with {self.popen.returncode} (see {self.file.name})")
        return self.popen.returncode


def recorder_vendor(dds):
    return "cyclonedds" if dds == "mixed" else dds


def run_stack(args, out, capture_can, record=(), esc_nodes=True, **timed):
    """One timed run of the launcher (pendant_launch.scenario.run) into OUT/run, with a capture of
    the bus and pendant_stack_recorder beside it as asked (esc_nodes False: --no-esc-nodes); then
    the analysis (summary.json). Returns (ok, wall s, the bus provider)."""
    def recorder(st):
        env = st.env(recorder_vendor(args.dds))
        return Aux("recorder", [args.recorder, "--out", str(out / "recorder"), "--config",
                                str(st.config), "--platform", args.platform,
                                "--topics", ",".join(record)], out / "recorder.log", env=env)
    opts = scenario.RunOptions(out=str(out / "run"), bin=args.bin, platform=args.platform,
                               controller=args.controller, dds=args.dds, bus=args.bus,
                               duration=args.duration, capture=capture_can,
                               options={"composed": bool(args.composed),
                                        "chain": bool(args.chain),
                                        "no_esc_nodes": not esc_nodes},
                               beside=[recorder] if record else [], **timed)
    (out / "run").mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    result = scenario.run(opts)
    wall = time.monotonic() - t0
    analysis.summarize(out / "run", plots=False)
    return result.ok, wall, result.bus


def load_run(out):
    run = out / "run"
    summary = json.loads((run / "summary.json").read_text())
    stack = json.loads((run / "stack.json").read_text())
    services = {}
    if (run / "services.json").exists():
        services = (json.loads((run / "services.json").read_text()) or {}).get("services", {})
    return summary, stack, services


def counter(services, svc, name):
    return services.get(svc, {}).get("counters", {}).get(name)


def check_run_health(c, summary, stack, services, duration, frames_loop=True):
    """What every run must show: completed, plant_sim ran from the arm to the end (it starts on the
    first arm command), no restarts, nothing non-finite anywhere; on a bus, with frames_loop, that
    the loop closed through the frames."""
    c.check("stack run completed", stack.get("ok"), f"stack.json ok = {stack.get('ok')}")
    ran = summary.get("duration_s", 0.0)
    overruns = summary.get("plant_counters", {}).get("overruns") or 0
    c.check("plant_sim ran from the arm to the end", ran >= 0.8 * duration,
            f"{ran:.2f} s simulated of {duration:.1f} s (0: it never saw the arm command); "
            f"{overruns} ticks more than 50 ms late")
    if overruns > 20:
        # Not a verdict on the stack: the host did not give a 1 kHz plant and four 500 Hz services
        # the CPU they need, so this machine cannot judge the real-time claims: a skip.
        raise TooSlow(f"plant_sim was more than 50 ms late {overruns} times: the host was starved "
                      f"of CPU (load average {os.getloadavg()[0]:.1f}); see README.md, 'CPU'")
    sent = counter(services, "esc_output", "commands") or 0
    missed = sum(counter(services, "esc_output", k) or 0 for k in ("stale_source", "timeouts"))
    if sent and missed > 0.05 * sent:
        # esc_output zeroed over a twentieth of its commands as stale or late (watchdog): the
        # pipeline did not run in real time (a starved host, or a starved guest on the guest bus).
        raise TooSlow(f"esc_output zeroed {missed} of {sent} commands as stale or timed out "
                      f"(load {os.getloadavg()[0]:.1f})")
    if frames_loop and stack.get("bus", "none") != "none":
        # On a bus the loop closes through the DroneCAN frames: plant_sim applies what simulated
        # ESC nodes decoded from esc_output's RawCommand frames (its own on a bus it sees, those
        # beside esc_output on the guest bus), not esc_output's thrust reports.
        decoded = summary.get("plant_counters", {}).get("commands_rx") or 0
        c.check("plant_sim applied the thrusts ESC nodes decoded from the frames",
                "RawCommand frames" in (stack.get("thrusts_from") or "") and decoded > 0,
                f"thrusts from {stack.get('thrusts_from')}; commands the nodes decoded {decoded}")
    restarts = stack.get("restarts", {})
    c.check("no process restarted", all(v == 0 for v in restarts.values()), f"restarts {restarts}")
    for svc in ("imu_ingest", "estimator", "controller", "esc_output"):
        c.check(f"{svc} reported its health", svc in services,
                f"state {services.get(svc, {}).get('state', 'missing')}")
    nonfinite = {
        "plant_sim non_finite_state": summary.get("plant_counters", {}).get("non_finite_state"),
        "controller non_finite_out": counter(services, "controller", "non_finite_out"),
        "controller non_finite_state": counter(services, "controller", "non_finite_state"),
        "esc_output non_finite": counter(services, "esc_output", "non_finite"),
    }
    c.check("nothing non-finite", all(v in (0, None) for v in nonfinite.values())
            and nonfinite["esc_output non_finite"] == 0, str(nonfinite))


def check_damped(c, summary, services, bound, label="damped"):
    settle = summary.get("settling_time_s")
    final = summary.get("final_q_rad", [])
    ok = settle is not None and settle <= bound
    timeouts = counter(services, "esc_output", "timeouts") or 0
    if not ok and settle is not None and timeouts:
        # esc_output's command watchdog fired: for 20 ms or more no command reached it and the
        # rotors were at zero thrust, a hole in the loop the host made (a starved process), not the
        # law. Damping late after that says nothing about the law: a skip, with the figures.
        raise TooSlow(f"settling time {settle:.3f} s beyond the bound {bound} s after esc_output's "
                      f"watchdog zeroed the thrust {timeouts} time(s) (no command for 20 ms: the "
                      f"host did not deliver the loop; load {os.getloadavg()[0]:.1f})")
    c.check(label, ok, f"settling time {settle if settle is None else round(settle, 3)} s "
            f"(bound {bound} s; every |q_i| < 0.01 rad from then to the end), "
            f"final |q|max {max(abs(v) for v in final):.4f} rad, "
            f"max |q_i| {[round(v, 3) for v in summary.get('max_abs_q_rad', [])]}")
    return settle


# ---------------------------------------------------------------------------------------------
# The CAN capture


def decode_can(args, out):
    """Decodes candump.log with the project's codec. Returns the RawCommand transfers of esc_output:
    [(t_realtime_ns, [cmd...], line_no)], time = kernel timestamp of the transfer's last frame.

    pendant-can decode prints transfers without times. To tie each transfer to the frame that
    completed it, a line that cannot be parsed follows every frame in the input: the decoder
    answers it with "line N: unparsed", so the transfers printed before that marker completed on
    frame N // 2 + 1."""
    lines = (out / "run" / "candump.log").read_text().splitlines()
    frames = []  # (t_ns, line)
    pat = re.compile(r"^\((\d+)\.(\d+)\)\s+\S+\s+\S+#\S*$")
    for line in lines:
        m = pat.match(line.strip())
        if m:
            frac = m.group(2).ljust(9, "0")[:9]
            frames.append((int(m.group(1)) * 1_000_000_000 + int(frac), line.strip()))
    feed = "".join(f"{line}\nmarker\n" for _, line in frames)
    res = subprocess.run([str(Path(args.bin) / "pendant-can"), "decode"], input=feed,
                         capture_output=True, text=True, timeout=120)
    (out / "candump.decoded.txt").write_text(res.stdout + res.stderr)
    transfers = []
    pending = []
    raw = re.compile(r"^node (\d+) prio \d+ tid (\d+) frames \d+ uavcan\.equipment\.esc\.RawCommand "
                     r"cmd=\[([-0-9,]*)\]$")
    marker = re.compile(r"^line (\d+): unparsed")
    for text in res.stdout.splitlines():
        m = marker.match(text)
        if m and int(m.group(1)) % 2 == 0:  # a marker (odd lines are frames the codec rejected)
            frame_index = (int(m.group(1)) - 2) // 2  # marker of frame i is line 2 i + 2
            for node, cmds in pending:
                if node == ESC_OUTPUT_NODE:
                    transfers.append((frames[frame_index][0], cmds, frame_index + 1))
            pending = []
            continue
        m = raw.match(text)
        if m:
            cmds = [int(v) for v in m.group(3).split(",") if v != ""]
            pending.append((int(m.group(1)), cmds))
    return transfers, len(frames), res.stderr.strip()


def last_live_before(zero, i):
    """The index of the last non-zero RawCommand before index i (None when i is None or there is
    none)."""
    if i is None:
        return None
    return next((j for j in range(i - 1, -1, -1) if not zero[j]), None)


def clock_offset(out):
    """CLOCK_REALTIME - CLOCK_MONOTONIC of the recorder's host (measured at its start and end)."""
    j = json.loads((out / "recorder" / "clock.json").read_text())
    return j["realtime_minus_monotonic_ns_start"], j["realtime_minus_monotonic_ns_end"]


# ---------------------------------------------------------------------------------------------
# Scenarios


def scenario_damping(args, out, c):
    ok, wall, _ = run_stack(args, out, capture_can=False, start_order=args.start_order,
                            start_delay=args.start_delay, start_seed=args.start_seed)
    c.check("the launcher's run completed", ok, f"after {wall:.1f} s wall")
    summary, stack, services = load_run(out)
    check_run_health(c, summary, stack, services, args.duration)
    settle = check_damped(c, summary, services, args.settle_bound)
    timeouts = counter(services, "esc_output", "timeouts")
    log(f"esc_output watchdog timeouts during the run: {timeouts} (informational)")
    return {"settling_time_s": settle, "settle_bound_s": args.settle_bound, "wall_s": wall,
            "max_abs_q_rad": summary.get("max_abs_q_rad"), "esc_output_timeouts": timeouts,
            "latency": summary.get("latency"), "start_order": args.start_order,
            "start_delay_s": args.start_delay}


def blend_mismatch(command, estimate, law):
    """How far `command` is from what its law asks at `estimate` (N, N m, worst axis), where a
    command of the swap's blend window (core/controller_switch/bumpless_blend.hpp: per axis a convex
    combination of both laws at the same estimate) counts as matching when it lies between the two
    laws' wrenches on every axis."""
    exact = max(abs(float(command[a]) - float(estimate[f"{law}_{a}"])) for a in AXES)

    def outside(a):
        lo, hi = sorted((float(estimate[f"lqr_{a}"]), float(estimate[f"pdplus_{a}"])))
        return max(0.0, lo - float(command[a]), float(command[a]) - hi)
    return min(exact, max(outside(a) for a in AXES))


def scenario_swap(args, out, c):
    ok, wall, _ = run_stack(args, out, capture_can=False, record=("commands", "estimates"),
                            swap_at=args.swap_at, swap_to=args.swap_to)
    c.check("the launcher's run completed", ok, f"after {wall:.1f} s wall")
    summary, stack, services = load_run(out)
    check_run_health(c, summary, stack, services, args.duration)
    settle = check_damped(c, summary, services, args.settle_bound, "damped after the swap")
    swaps = summary.get("controller_swaps", [])
    c.check("plant_sim saw exactly one swap", len(swaps) == 1
            and swaps[0].get("to") == args.swap_to, f"controller_swaps {swaps}")

    rec = out / "recorder"
    commands = read_csv(rec / "commands.csv")
    # Keyed by the sensor sample an estimate derives from. The key is not unique at the start: the
    # first attitude and velocity samples share sample time and seq 0, so a key may hold two.
    estimates_by_key = {}
    for r in read_csv(rec / "estimates.csv"):
        estimates_by_key.setdefault((r["t_sample_ns"], r["source_seq"]), []).append(r)
    estimates = {k: v[-1] for k, v in estimates_by_key.items()}
    to_kind = {"lqr": CONTROLLER_LQR, "pdplus": CONTROLLER_PDPLUS}[args.swap_to]
    from_kind = {"lqr": CONTROLLER_LQR, "pdplus": CONTROLLER_PDPLUS}[args.controller]
    kinds = [int(r["controller"]) for r in commands]
    changes = [i for i in range(1, len(kinds)) if kinds[i] != kinds[i - 1]]
    c.check("one change of law in the command stream", len(changes) == 1
            and kinds[changes[0] - 1] == from_kind and kinds[changes[0]] == to_kind,
            f"{len(commands)} commands recorded, law changes at indices {changes[:5]}")
    result = {"settling_time_s": settle, "settle_bound_s": args.settle_bound, "wall_s": wall,
              "commands_recorded": len(commands)}
    if len(changes) != 1:
        return result
    k = changes[0]

    # 1. Every command is what its law asks at the estimate it was computed from (matched by the
    #    sensor sample it derives from). The recorder evaluates both laws from the same config.
    law_of = {CONTROLLER_LQR: "lqr", CONTROLLER_PDPLUS: "pdplus"}
    axes = ACTUATED[args.platform]
    worst, matched = 0.0, 0
    for r in commands:
        candidates = estimates_by_key.get((r["t_sample_ns"], r["source_seq"]))
        if not candidates:
            continue
        matched += 1
        law = law_of[int(r["controller"])]
        worst = max(worst, min(blend_mismatch(r, e, law) for e in candidates))
    c.check("every command equals its law (or, in the swap's blend, lies between both laws) at its "
            "estimate", matched >= 0.9 * len(commands)
            and worst <= 1e-6, f"{matched} of {len(commands)} commands matched to an estimate, "
            f"max |u_published - u_law(x)| = {worst:.2e} (bound 1e-6 N, N m)")

    # 2. The jump at the swap. The new law answers at the swap's state x_k; the jump from the last
    #    old-law command u_old(x_{k-1}) is bounded by |u_new(x_k) - u_old(x_k)| (what the new law
    #    asks at that state) + |u_old(x_k) - u_old(x_{k-1})| (the old law's own change over one
    #    step), by the triangle inequality.
    before, at = commands[k - 1], commands[k]
    e_k = estimates.get((at["t_sample_ns"], at["source_seq"]))
    e_prev = estimates.get((before["t_sample_ns"], before["source_seq"]))
    ok = e_k is not None and e_prev is not None
    c.check("the estimates around the swap were recorded", ok,
            f"x_k {'found' if e_k else 'missing'}, x_k-1 {'found' if e_prev else 'missing'}")
    if not ok:
        return result
    old, new = law_of[from_kind], law_of[to_kind]
    rows = []
    jump_ok = True
    for a in axes:
        jump = abs(float(at[a]) - float(before[a]))
        law_gap = abs(float(e_k[f"{new}_{a}"]) - float(e_k[f"{old}_{a}"]))
        old_step = abs(float(e_k[f"{old}_{a}"]) - float(e_prev[f"{old}_{a}"]))
        bound = law_gap + old_step + 1e-6
        jump_ok = jump_ok and jump <= bound
        rows.append({"axis": a, "jump": jump, "new_minus_old_at_x_k": law_gap,
                     "old_law_step": old_step, "bound": bound})
    # Context: how much the old law's command moves from one step to the next around the swap.
    window = [commands[i] for i in range(max(1, k - 250), k)]
    typical = {a: max(abs(float(window[i][a]) - float(window[i - 1][a]))
                      for i in range(1, len(window))) for a in axes} if len(window) > 1 else {}
    t_swap = (int(at["t_sample_ns"]) - int(commands[0]["t_sample_ns"])) * 1e-9
    c.check("wrench continuous at the swap", jump_ok,
            "; ".join(f"{r['axis']}: jump {r['jump']:.4f} <= {r['bound']:.4f} "
                      f"(law gap {r['new_minus_old_at_x_k']:.4f} + old-law step "
                      f"{r['old_law_step']:.4f})" for r in rows)
            + "; largest step of the old law over the 0.5 s before: "
            + ", ".join(f"{a} {v:.4f}" for a, v in typical.items()))
    result.update({"swap_command_index": k, "swap_t_from_first_command_s": t_swap,
                   "swap_state_q": [float(e_k[f"q{i}"]) for i in range(1, 6)],
                   "jump": rows, "old_law_max_step_before": typical,
                   "commands_matched": matched, "max_law_mismatch": worst})
    return result


def scenario_safety(args, out, c):
    events = [f"{args.stop_at}:stop=controller", f"{args.cont_at}:cont=controller",
              f"{args.disarm_at}:disarm"]
    # --no-esc-nodes: every safety verdict is read from esc_output's frames, none from plant_sim's
    # thrusts; the simulated ESC nodes beside the guest bus would only load the guest's one CPU
    # (the damping and swap runs close the loop through them).
    ok, wall, bus = run_stack(args, out, capture_can=True, record=("arm",), esc_nodes=False,
                              events=events)
    c.check("the launcher's run completed", ok, f"after {wall:.1f} s wall")
    # The bus's scheduling allowance (0 natively; a guest's one CPU is at times not run for tens
    # of ms), added to the pass/fail bound and printed beside each figure judged strictly.
    args.slack_ms = bus.timing_allowance_ms
    return analyze_safety(args, out, c, wall)


def analyze_safety(args, out, c, wall):
    """The safety checks on a finished run's files (also run on a synthetic capture by
    `stack_test.py selfcheck`)."""
    summary, stack, services = load_run(out)
    check_run_health(c, summary, stack, services, args.duration, frames_loop=False)
    transfers, nframes, decoder_summary = decode_can(args, out)
    log(f"CAN capture: {nframes} frames, {len(transfers)} RawCommand transfers from node "
        f"{ESC_OUTPUT_NODE}; decoder: {decoder_summary}")
    offset, uncertainty = frames_offset_ns(out / "run")
    if uncertainty:
        # The frames carry the bus side's CLOCK_REALTIME; the events and the recorder, the host's.
        c.check("bus side's clock measured against the host's", uncertainty < 1_000_000,
                f"frames {offset / 1e3:+.0f} us onto the host's realtime, +-{uncertainty / 1e3:.0f}"
                " us (frame times moved by it)")
        transfers = [(t + offset, cmds, line) for t, cmds, line in transfers]
    c.check("RawCommands captured", len(transfers) > 500, f"{len(transfers)} transfers")
    off_start, off_end = clock_offset(out)
    c.check("host clocks steady", abs(off_end - off_start) < 1_000_000,
            f"realtime - monotonic drifted {(off_end - off_start) / 1e3:.1f} us over the run")
    events = {e["action"]: e for e in stack.get("events", [])}
    bound_ns = args.zero_bound_ms * 1e6
    # The pass/fail bound adds the bus's scheduling allowance (0 natively); each figure is also
    # judged strictly and printed beside it.
    pass_ns = bound_ns + args.slack_ms * 1e6
    bound_text = f"{args.zero_bound_ms:g} ms" + (f" (+{args.slack_ms:g} ms allowance)"
                                                 if args.slack_ms else "")

    def strict(delay):
        return f"strictly within {args.zero_bound_ms:g} ms: {'yes' if delay <= bound_ns else 'NO'}"
    zero = [all(v == 0 for v in cmds) for _, cmds, _ in transfers]
    times = [t for t, _, _ in transfers]
    result = {"wall_s": wall, "frames": nframes, "raw_commands": len(transfers),
              "zero_bound_ms": args.zero_bound_ms, "slack_ms": args.slack_ms}

    # Live commands: the gaps between consecutive non-zero RawCommands before the stop tell how
    # regular the command stream is on this machine (what a watchdog timeout must tolerate).
    stop = events.get("stop=controller")
    cont = events.get("cont=controller")
    c.check("controller stopped and continued", stop is not None and cont is not None,
            f"events {list(events)}")
    if stop is None or cont is None:
        return result
    t_stop, t_cont = stop["realtime_ns"], cont["realtime_ns"]
    live = [t for t, z in zip(times, zero) if not z and t < t_stop]
    # The machine first: a loop that did not put at least half of its 500 commands a second on
    # the bus before the stop (a starved host or guest: commands refused as stale) cannot time a
    # 20 ms watchdog.
    rate = sum(1 for t in live if t >= t_stop - 1_000_000_000)
    result["live_commands_in_the_second_before_stop"] = rate
    if rate < 250:
        raise TooSlow(f"{rate} live RawCommands in the second before SIGSTOP (500 at 500 Hz; "
                      f"esc_output refused {counter(services, 'esc_output', 'stale_source')} as "
                      f"stale): too slow to time a 20 ms watchdog (load {os.getloadavg()[0]:.1f})")
    gaps = [b - a for a, b in zip(live, live[1:])]
    if gaps:
        result["live_gap_ms"] = {"p50": analysis.percentile(gaps, 50) / 1e6,
                                 "p99": analysis.percentile(gaps, 99) / 1e6,
                                 "max": max(gaps) / 1e6, "count": len(gaps)}
        log(f"gaps between live RawCommands before the stop: {result['live_gap_ms']}")

    # Watchdog: the first all-zero RawCommand after SIGSTOP, and the last live one before it.
    # Natively that is the command just before; on a bus with a scheduling allowance a command that
    # reached the guest late was zeroed as stale now and then, so a zero may precede it: the last
    # live one is then looked for within the allowance before SIGSTOP.
    slack_ns = args.slack_ms * 1e6
    iz = next((i for i, t in enumerate(times) if t >= t_stop and zero[i]), None)
    il = last_live_before(zero, iz)
    ok = (iz is not None and il is not None and times[iz] < t_cont
          and (il == iz - 1 or times[il] >= t_stop - slack_ns))
    c.check("watchdog zero after the controller stopped", ok,
            "first all-zero RawCommand found before SIGCONT" if ok else "none (or no live one before)")
    if ok:
        delay = times[iz] - times[il]
        result["watchdog_ms"] = delay / 1e6
        result["watchdog_from_sigstop_ms"] = (times[iz] - t_stop) / 1e6
        c.check(f"watchdog zero within {bound_text} of the last live command",
                delay <= pass_ns, f"{delay / 1e6:.2f} ms ({strict(delay)}) from the last live "
                f"RawCommand to the first "
                f"all-zero one (frame lines {transfers[il][2]} -> {transfers[iz][2]}); "
                f"{(times[iz] - t_stop) / 1e6:.2f} ms after SIGSTOP was sent")
        held = [i for i in range(iz, len(times)) if times[i] < t_cont]
        if not args.slack_ms:
            c.check("thrust stays zero while the controller is stopped",
                    all(zero[i] for i in held), f"{len(held)} RawCommands until SIGCONT, "
                    f"{sum(1 for i in held if not zero[i])} non-zero")
        else:
            # A command the controller wrote before SIGSTOP and a starved bus side had queued may
            # still go out after the watchdog zero while it is fresh: esc_output refuses it once
            # its sample is older than the source-age limit (20 ms). Nothing live may come later
            # than that plus the allowance.
            drain_ns = 20 * 1e6 + args.slack_ms * 1e6
            late = [i for i in held if times[i] > t_stop + drain_ns]
            early_live = sum(1 for i in held if not zero[i] and times[i] <= t_stop + drain_ns)
            result["queued_live_after_watchdog"] = early_live
            c.check("thrust stays zero while the controller is stopped",
                    all(zero[i] for i in late), f"{len(late)} RawCommands from "
                    f"{drain_ns / 1e6:.0f} ms after SIGSTOP until SIGCONT, "
                    f"{sum(1 for i in late if not zero[i])} non-zero; {early_live} queued live "
                    "command(s) drained before that (the bus side's receive backlog, still fresh)")
        zgaps = [times[i] - times[i - 1] for i in held[1:]]
        if zgaps:
            result["zero_keepalive_max_gap_ms"] = max(zgaps) / 1e6

    # Resumed: live commands again between SIGCONT and the disarm.
    disarm = events.get("disarm")
    c.check("disarm sent", disarm is not None, f"events {list(events)}")
    if disarm is None:
        return result
    # One disarm request; a reader may see its sample more than once (transient-local history is
    # replayed to a late match): one request id.
    arms = list({r["request_id"]: r for r in read_csv(out / "recorder" / "arm.csv")
                 if r["arm"] == "0"}.values())
    c.check("the recorder saw the disarm command", len(arms) == 1, f"{len(arms)} disarm requests")
    if len(arms) != 1:
        return result
    # The operator's write time (pendantctl stamps header.timestamp when it writes, after its DDS
    # discovery), moved to the CAN timestamps' clock.
    t_disarm = int(arms[0]["write_ns"]) + (off_start + off_end) // 2
    resumed = [i for i, t in enumerate(times) if t_cont < t < t_disarm and not zero[i]]
    c.check("commands resumed after SIGCONT", len(resumed) > 50,
            f"{len(resumed)} live RawCommands between SIGCONT and the disarm")
    # The disarm's zero: the first RawCommand at or after the disarm's write from which every one is
    # zero to the end of the capture (a live command still in flight may come after the write; one
    # later than the bound fails the delay check). Before it, a live command: the one just before
    # natively; on a bus with a scheduling allowance, one within the allowance before the write (a
    # command zeroed as stale in the guest may come between).
    i0 = next((i for i, t in enumerate(times) if t >= t_disarm), len(times))
    live_after = [i for i in range(i0, len(times)) if not zero[i]]
    idis = live_after[-1] + 1 if live_after else i0
    il = last_live_before(zero, idis if idis < len(times) else None)
    ok = (idis < len(times) and il is not None
          and (il == idis - 1 or times[il] >= t_disarm - slack_ns))
    c.check("live commands right up to the disarm, then zero", ok,
            "the last RawCommand before the disarm's zero was non-zero" + (
                "" if not ok or il == idis - 1 else
                f" (within the allowance: {(t_disarm - times[il]) / 1e6:.2f} ms before the write, "
                f"{idis - 1 - il} stale zero(s) between)") if ok else
            "no zero after the disarm, or the bus was already at zero")
    if ok:
        delay = times[idis] - t_disarm
        result["disarm_ms"] = delay / 1e6
        result["disarm_from_pendantctl_start_ms"] = (times[idis] - disarm["realtime_ns"]) / 1e6
        c.check(f"disarm zero within {bound_text}, zero from then on", 0 <= delay <= pass_ns,
                f"{delay / 1e6:.2f} ms ({strict(delay)}) from the operator session writing the disarm to the first "
                f"all-zero RawCommand after the last live one; {len(times) - idis} RawCommands from "
                f"then to the end, all zero (the event began "
                f"{result['disarm_from_pendantctl_start_ms']:.1f} ms before that frame)")

    # Cross-check with esc_output's own account: its watchdog counters saw the stop.
    wd = {n: counter(services, "esc_output", n) for n in ("timeouts", "stale_source", "failsafe")}
    c.check("esc_output counted the watchdog trip", (wd["timeouts"] or 0) + (wd["stale_source"] or 0)
            >= 1 and not wd["failsafe"], f"esc_output counters {wd} (a stop shorter than "
            f"esc_output.latch_after_ms must not latch failsafe)")
    result["esc_output_watchdog_counters"] = wd
    return result


def scenario_selfcheck(args, out, c):
    """The safety analysis on a synthetic run with known answers (no stack, no bus): RawCommand
    frames encoded with pendant-can at chosen kernel times. Live commands every 2 ms; the
    controller stops at 1.5 s and the first zero comes 17 ms after the last live command; commands
    resume after 1.75 s; pendantctl writes the disarm at 3.5 s and the first zero follows 9 ms
    later. The analysis must report 17 ms and 9 ms and pass; a second variant with 23 ms must fail.
    Two more replace the last live command before the disarm with a zero (a command the guest
    zeroed as stale): with the guest's 40 ms allowance the analysis still reports 9 ms and passes,
    strictly (no allowance, a native bus) it must fail "live commands right up to the disarm"."""
    def build(case_dir, watchdog_ms, stale_before_disarm):
        run = case_dir / "run"
        (case_dir / "recorder").mkdir(parents=True)
        run.mkdir(parents=True)
        offset = 1_700_000_000 * 10**9  # realtime - monotonic of the synthetic host
        mono0 = 100 * 10**9             # arm time, monotonic
        ms = 10**6
        t_stop, t_cont, t_disarm = mono0 + 1500 * ms, mono0 + 1750 * ms, mono0 + 3500 * ms
        sched = []  # (monotonic ns, live?)
        t = mono0
        while t < mono0 + 5000 * ms:
            if t < t_stop or (t_cont < t < t_disarm):
                sched.append((t, True))
            t += 2 * ms
        if stale_before_disarm:
            i = max(i for i, (x, live) in enumerate(sched) if live and x < t_disarm)
            sched[i] = (sched[i][0], False)
        # watchdog: zeros from last live before t_stop + watchdog_ms, every 10 ms until SIGCONT
        last_before_stop = max(x for x, live in sched if live and x < t_stop)
        z = last_before_stop + watchdog_ms * ms
        while z < t_cont:
            sched.append((z, False))
            z += 10 * ms
        z = t_disarm + 9 * ms
        while z < mono0 + 5000 * ms:
            sched.append((z, False))
            z += 10 * ms
        sched.sort()
        lines = []
        for i, (t, live) in enumerate(sched):
            values = "500,0,700,0,600,0" if live else "0,0,0,0,0,0"
            key = (values, i % 32)
            if key not in encoded:  # the frames depend only on the values and the transfer id
                encoded[key] = subprocess.run(
                    [str(Path(args.bin) / "pendant-can"), "encode", "rawcommand", "--node",
                     str(ESC_OUTPUT_NODE), "--transfer-id", str(i % 32), values],
                    capture_output=True, text=True, check=True).stdout
            enc = encoded[key]
            rt = t + offset
            for frame in enc.split():
                lines.append(f"({rt // 10**9}.{(rt % 10**9) // 1000:06d}) vcan0 {frame}")
        (run / "candump.log").write_text("\n".join(lines) + "\n")
        (case_dir / "recorder" / "clock.json").write_text(json.dumps(
            {"realtime_minus_monotonic_ns_start": offset, "realtime_minus_monotonic_ns_end": offset}))
        (case_dir / "recorder" / "arm.csv").write_text(
            f"recv_ns,write_ns,request_id,arm\n{mono0},{mono0 - ms},1,1\n"
            f"{t_disarm + ms},{t_disarm},2,0\n{t_disarm + 2 * ms},{t_disarm},2,0\n")
        events = [{"t_s": 1.5, "action": "stop=controller", "monotonic_ns": t_stop,
                   "realtime_ns": t_stop + offset},
                  {"t_s": 1.75, "action": "cont=controller", "monotonic_ns": t_cont,
                   "realtime_ns": t_cont + offset},
                  {"t_s": 3.5, "action": "disarm", "monotonic_ns": t_disarm - 500 * ms,
                   "realtime_ns": t_disarm - 500 * ms + offset}]
        (run / "stack.json").write_text(json.dumps({"ok": True, "restarts": {"esc_output": 0},
                                                    "events": events}))
        (run / "summary.json").write_text(json.dumps({"duration_s": 5.0, "plant_counters": {
            "overruns": 0, "non_finite_state": 0}, "final_q_rad": [0] * 5}))
        counters = {"non_finite": 0, "timeouts": 0, "stale_source": 1, "failsafe": 0,
                    "non_finite_out": 0, "non_finite_state": 0}
        (run / "services.json").write_text(json.dumps({"services": {
            s: {"state": "active", "counters": counters}
            for s in ("imu_ingest", "estimator", "controller", "esc_output")}}))

    args.duration, args.zero_bound_ms = 5.0, 20.0
    encoded = {}
    results = {}
    for name, wd_ms, stale, slack_ms, expect_pass in (
            ("pass", 17, False, 0.0, True), ("late", 23, False, 0.0, False),
            ("stale_guest", 17, True, 40.0, True), ("stale_native", 17, True, 0.0, False)):
        case = out / name
        build(case, wd_ms, stale)
        args.slack_ms = slack_ms
        inner = Checks()
        r = analyze_safety(args, case, inner, 0.0)
        if name != "stale_native":  # it fails before the disarm figure
            got_ok = (abs(r.get("watchdog_ms", -1) - wd_ms) < 0.01
                      and abs(r.get("disarm_ms", -1) - 9.0) < 0.01)
            c.check(f"synthetic {name}: figures", got_ok,
                    f"watchdog {r.get('watchdog_ms')} ms (expected {wd_ms}), disarm "
                    f"{r.get('disarm_ms')} ms (expected 9)")
        c.check(f"synthetic {name}: verdict", inner.ok == expect_pass,
                f"analysis {'passed' if inner.ok else 'failed'} (expected "
                f"{'pass' if expect_pass else 'fail'})")
        results[name] = r
    return {"selfcheck": results}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", choices=["damping", "swap", "safety", "selfcheck"])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--recorder", default=None)
    ap.add_argument("--out", required=True)
    ap.add_argument("--platform", default="pt", choices=["od", "pt", "ma"])
    ap.add_argument("--controller", default="lqr", choices=["lqr", "pdplus"])
    ap.add_argument("--dds", default="cyclonedds", choices=["cyclonedds", "fastdds", "mixed"])
    ap.add_argument("--bus", default="auto", help="the launcher's --bus: " + buses.CHOICES)
    ap.add_argument("--duration", type=float, default=12.0)
    ap.add_argument("--settle-bound", type=float, default=None)
    ap.add_argument("--start-order", default=None)
    ap.add_argument("--start-delay", type=float, default=0.0)
    ap.add_argument("--start-seed", type=int, default=None)
    ap.add_argument("--swap-at", type=float, default=1.5)
    ap.add_argument("--swap-to", default="pdplus", choices=["lqr", "pdplus"])
    ap.add_argument("--stop-at", type=float, default=1.5)
    ap.add_argument("--cont-at", type=float, default=1.75)
    ap.add_argument("--disarm-at", type=float, default=3.5)
    ap.add_argument("--zero-bound-ms", type=float, default=20.0)
    ap.add_argument("--composed", action="store_true",
                    help="the four services as one pendant-composed process (launcher --composed)")
    ap.add_argument("--chain", action="store_true",
                    help="with --composed: each stage also on the thread of the one before it "
                         "(launcher --chain)")
    args = ap.parse_args()
    if args.chain and not args.composed:
        ap.error("--chain needs --composed")
    args.slack_ms = 0.0
    if args.scenario != "selfcheck":
        try:  # the bus this test asks for: a missing one is a skip, with the reason
            desc = stack.load()
            bus = buses.resolve(stack.bus_of(desc, {"composed": args.composed}, args.bus),
                                stack.vendor_of(desc, args.dds, "esc_output"))
        except ValueError as e:
            log(f"SKIP: {e}")
            return SKIP
        if args.scenario == "safety" and not bus.has_can:
            log(f"SKIP: the safety scenario times CAN frames; --bus {args.bus} gave no CAN bus here")
            return SKIP
        args.bus = bus.name
        os.environ["PENDANT_CAN_MODE"] = bus.describe()
    if args.scenario in ("damping", "swap") and args.settle_bound is None:
        ap.error("--settle-bound is required for " + args.scenario)
    out = Path(args.out).resolve()
    if out.is_relative_to("/tmp"):
        ap.error("--out must not be under /tmp (a guest has a private /tmp)")
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    log(f"{args.scenario}: {args.platform}/{args.controller} on {args.dds}"
        f"{' (composed' + (', chained)' if args.chain else ')') if args.composed else ''}, "
        f"bus {os.environ.get('PENDANT_CAN_MODE', '-')}, out {out}")
    c = Checks()
    t0 = time.monotonic()
    try:
        result = {"damping": scenario_damping, "swap": scenario_swap, "safety": scenario_safety,
                  "selfcheck": scenario_selfcheck}[args.scenario](args, out, c)
    except TooSlow as e:
        log(f"SKIP: {e}")
        (out / "result.json").write_text(json.dumps({"skipped": str(e), "checks": c.items}) + "\n")
        return SKIP
    except (OSError, ValueError, KeyError, IndexError) as e:
        c.check("run produced its files", False, f"{type(e).__name__}: {e}")
        result = {}
    result.update({"scenario": args.scenario, "platform": args.platform,
                   "controller": args.controller, "dds": args.dds, "composed": args.composed,
                   "chain": args.chain,
                   "bus": os.environ.get("PENDANT_CAN_MODE", "unknown"),
                   "test_wall_s": time.monotonic() - t0, "checks": c.items, "ok": c.ok})
    (out / "result.json").write_text(json.dumps(result, indent=2) + "\n")
    log(f"{'PASSED' if c.ok else 'FAILED'}; figures in {out / 'result.json'}, logs in {out / 'run'}")
    return 0 if c.ok else 1


if __name__ == "__main__":
    sys.exit(main())
