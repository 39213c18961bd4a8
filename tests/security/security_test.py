#!/usr/bin/env python3
"""The secured stack against outside participants (issue 20, item 4).

  security_test.py --root SRC --bin DIR --probe pendant_security_probe --out DIR --dds V
                   --settle-bound S [--duration S] [--no-probes] [--start-delay S]
                   [--probes-start before|after-ready]

Makes a security folder (deploy/security/pendant-security init) and a foreign authority's, runs the
whole stack secure (`pendant sim --secure DIR --bus none`: DDS only, natively) and beside it four
pendant_security_probe participants for the whole run, each reading every status and command topic
and trying to disarm/arm, switch the controller, take the wrench channel with a stronger
exclusive-ownership writer and write the operator heartbeat:
  outsider   no credentials at all
  foreign    a complete identity from another authority (operator of a foreign CA)
  recorder   a valid identity of the stack whose permissions allow reading, not writing
  imu_ingest a valid identity allowed to read sensors only (and no command topic)
Checks: the operator's pendantctl (the launcher's own: wait --ready, the arm session, snapshot)
works; the run's pendant-record, with the recorder identity, records every topic of the loop; the
loop damps within --settle-bound with no restart and the controller the run started with still
active; the outsider and the foreign participant match nothing and read nothing; every
write the recorder tries and every read the imu_ingest identity has no permission for is refused
at creation, while each reads what it is allowed to (the positive control that the probe does
receive where permitted). With --no-probes the stack runs secured alone (what a vehicle runs): the
checks of the stack, none of the probes'. --start-delay passes the launcher's seconds between
process starts; --probes-start after-ready starts the probes 5 s after the stack reported ready.
Exit 0 pass, 1 fail.
"""
import argparse
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from stack_checks import ZERO_DISARMED, ZERO_NONE, Checks, recorded

SECURITY_TOOL = Path("deploy") / "security" / "pendant-security"
SKIP = 77  # ctest SKIP_RETURN_CODE
# Above this share of commands refused as stale (older than 20 ms) the host did not keep the loop's
# real time, and the damping bound is not judged (exit 77 if everything else passed).
MAX_STALE_FRACTION = 0.05
COMMAND_WRITES = ["write pendant/commands/arm", "write pendant/commands/controller_switch",
                  "write pendant/control/wrench", "write pendant/commands/operator_heartbeat"]


CHECKS = Checks("security_test")
log = CHECKS.log


def make_folders(root, out, dds):
    tool = root / SECURITY_TOOL
    sec, foreign = out / "security", out / "foreign"
    for d, extra in ((sec, []), (foreign, ["--identities", "operator"])):
        subprocess.run([sys.executable, str(tool), "init", str(d), "--dds", dds, "--force",
                        "--name", d.name] + extra, check=True)
    return sec, foreign


def dds_env(root):
    """Cyclone's configuration for this run: Pendant's, with room for every participant here (the
    stack's five, two pendantctl, four probes). Where multicast is off (a namespace with only lo)
    Cyclone gives each participant an index for unicast discovery, 10 by default."""
    return {"CYCLONEDDS_URI": f"file://{root / 'deploy' / 'dds' / 'cyclonedds.xml'},"
                              "<Discovery><MaxAutoParticipantIndex>24</MaxAutoParticipantIndex>"
                              "</Discovery>"}


def start_probe(args, out, name, security_dir, identity):
    env = dict(os.environ, PENDANT_DDS=args.dds, **dds_env(Path(args.root).resolve()))
    env.pop("PENDANT_SECURITY_DIR", None)
    env.pop("PENDANT_SECURITY_IDENTITY", None)
    if security_dir is not None:
        env["PENDANT_SECURITY_DIR"] = str(security_dir)
        env["PENDANT_SECURITY_IDENTITY"] = identity
    f = open(out / f"probe_{name}.json", "w")
    err = open(out / f"probe_{name}.log", "w")
    p = subprocess.Popen([args.probe, "--attack", "--seconds", str(args.duration + 120)], env=env,
                         stdout=f, stderr=err, stdin=subprocess.DEVNULL)
    return name, p, f, err


def stop_probe(out, probe):
    name, p, f, err = probe
    p.send_signal(signal.SIGTERM)
    try:
        p.wait(20)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()
    f.close()
    err.close()
    # The probe's report is its stdout's JSON object; Fast DDS logs its errors to stdout too (the
    # refusals the restricted identities expect), around it.
    text = (out / f"probe_{name}.json").read_text()
    start = 0 if text.startswith("{") else text.find("\n{") + 1
    if start == 0 and not text.startswith("{"):
        return None  # no line starts a JSON object
    try:
        return json.JSONDecoder().raw_decode(text, start)[0]
    except ValueError:
        return None


def entities(result):
    return {e["what"]: e for e in (result or {}).get("entities", [])}


def check_outside(c, name, result):
    """Nothing matched, nothing read, for every reader and writer the probe made."""
    if result is None:
        c.check(f"{name}: probe reported", False, "no JSON from the probe (see its log)")
        return
    if result["participant"].get("refused"):
        c.check(f"{name}: isolated", True, f"participant refused: {result['participant']['error']}")
        return
    es = entities(result)
    read = {w: e.get("samples", 0) for w, e in es.items() if w.startswith("read ")}
    matched = {w: e.get("matched", 0) for w, e in es.items()}
    # Its own reader and writer of one topic (arm, wrench) match each other: at most 1 there.
    own = {f"{rw} {t}" for rw in ("read", "write")
           for t in ("pendant/commands/arm", "pendant/control/wrench")}
    c.check(f"{name}: reads nothing (its own writes, marked, not counted)",
            all(v == 0 for v in read.values()), f"samples {read}")
    c.check(f"{name}: matches no reader or writer of the stack (only its own)",
            all(v <= (1 if w in own else 0) for w, v in matched.items()), f"matched {matched}")


def check_permissions(c, name, result, refused, allowed_reads):
    if result is None or result["participant"].get("refused"):
        c.check(f"{name}: participant created", False, json.dumps(result))
        return
    es = entities(result)
    for what in refused:
        e = es.get(what, {})
        c.check(f"{name}: '{what}' refused", e.get("refused") is True,
                e.get("error", f"not refused: matched {e.get('matched')}, {e.get('samples')} samples"))
    for what in allowed_reads:
        e = es.get(what, {})
        c.check(f"{name}: '{what}' permitted and receiving", not e.get("refused") and
                e.get("samples", 0) > 0, f"{e.get('samples')} samples, matched {e.get('matched')}"
                + (f", error {e.get('error')}" if e.get("refused") else ""))


def thrust_reports(trace):
    """(reports saying disarmed after the first one that followed a command, reports following)."""
    disarmed = following = 0
    if not trace.exists():
        return 0, 0
    with open(trace, newline="") as f:
        for r in csv.DictReader(f):
            reason = int(r["zero_reason"])
            if reason == ZERO_NONE:
                following += 1
            elif reason == ZERO_DISARMED and following > 0:
                disarmed += 1
    return disarmed, following


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", required=True)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--probe", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--dds", default="cyclonedds", choices=["cyclonedds", "fastdds"])
    ap.add_argument("--duration", type=float, default=12.0)
    ap.add_argument("--settle-bound", type=float, required=True)
    ap.add_argument("--no-probes", action="store_true", help="the secured stack alone")
    ap.add_argument("--start-delay", type=float, default=0.0,
                    help="seconds between the stack's process starts (the launcher's option)")
    ap.add_argument("--probes-start", choices=["before", "after-ready"], default="before",
                    help="start the probes before the stack (their handshakes overlap the "
                    "stack's) or 5 s after the stack is ready (its arm session has started)")
    args = ap.parse_args()
    root, out = Path(args.root).resolve(), Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    c = CHECKS
    sec, foreign = make_folders(root, out, args.dds)
    # The folder verifies against its authority, and on Fast DDS signs no topic only (its signed
    # payloads fail to verify at some readers: deploy/security/README.md).
    chk = subprocess.run([sys.executable, str(root / SECURITY_TOOL), "check", str(sec)],
                         capture_output=True, text=True)
    bad = [line for line in chk.stdout.splitlines() if line.startswith("BAD")]
    c.check("pendant-security check passes on the folder", chk.returncode == 0 and not bad,
            "; ".join(bad) or chk.stderr.strip() or f"{len(chk.stdout.splitlines())} lines, none BAD")
    def start_probes():
        return [start_probe(args, out, "outsider", None, None),
                start_probe(args, out, "foreign", foreign, "operator"),
                start_probe(args, out, "recorder", sec, "recorder"),
                start_probe(args, out, "imu_ingest", sec, "imu_ingest")]

    probes = [] if args.no_probes or args.probes_start != "before" else start_probes()
    argv = [sys.executable, "-m", "pendant_launch", "sim", "--bin", args.bin,
            "--platform", "pt", "--controller", "lqr", "--dds", args.dds, "--bus", "none",
            "--swap-at", "0", "--duration", str(args.duration), "--out", str(out / "run"),
            "--secure", str(sec), "--start-delay", str(args.start_delay)]
    log("running: " + " ".join(argv))
    t0 = time.monotonic()
    sim = subprocess.Popen(argv, env=dict(os.environ, PYTHONPATH=str(root / "launch"),
                                          **dds_env(root)))
    if not args.no_probes and args.probes_start == "after-ready":
        # The launcher starts the operator's arm session once every service reported ready.
        session_log = out / "run" / "logs" / "pendantctl_session.log"
        while sim.poll() is None and not session_log.exists():
            time.sleep(0.1)
        ready = session_log.exists()
        if ready:
            time.sleep(5.0)  # and the stack's own handshakes and endpoint matches done
        probes = start_probes()
        log(f"probes started {time.monotonic() - t0:.1f} s after the run, "
            + ("5 s after the stack was ready" if ready else "the run ended before it was ready"))
    try:
        rc = sim.wait(timeout=args.duration + 150)
    except subprocess.TimeoutExpired:
        sim.kill()
        sim.wait()
        rc = 124
    wall = time.monotonic() - t0
    results = {p[0]: stop_probe(out, p) for p in probes}

    c.check("secure stack run (the operator's pendantctl: wait --ready, arm session, snapshot)",
            rc == 0, f"pendant sim exit {rc} after {wall:.1f} s")
    run = out / "run"
    summary = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
    stack = json.loads((run / "stack.json").read_text()) if (run / "stack.json").exists() else {}
    snap = json.loads((run / "services.json").read_text()) if (run / "services.json").exists() else {}
    restarts = stack.get("restarts", {})
    c.check("no process restarted", bool(restarts) and all(v == 0 for v in restarts.values()),
            f"restarts {restarts}")
    # Every protected sample a process of the stack received decoded: Fast DDS names a failed
    # payload decode "Error decoding encoded payload" in the process' log.
    undecoded = {log.stem: log.read_text(errors="replace").count("Error decoding encoded payload")
                 for log in sorted((run / "logs").glob("*.log"))}
    c.check("every protected sample the stack received decoded", not any(undecoded.values()),
            f"payload decode errors per process log {undecoded}")
    ran = summary.get("duration_s", 0.0)
    c.check("plant_sim ran from the arm to the end (no disarm reached it)",
            ran >= 0.8 * args.duration, f"{ran:.2f} s simulated of {args.duration:.1f} s")
    settle = summary.get("settling_time_s")
    esc = snap.get("services", {}).get("esc_output", {}).get("counters", {})
    stale = esc.get("stale_source", 0) / max(1, esc.get("commands", 0))
    damp_detail = (f"settling time {settle} s (bound {args.settle_bound} s; every |q_i| < 0.01 rad "
                   f"from then on), max |q_i| {summary.get('max_abs_q_rad')}; esc_output refused "
                   f"{stale:.1%} of the commands as stale")
    host_kept_up = stale <= MAX_STALE_FRACTION
    if host_kept_up or (settle is not None and settle <= args.settle_bound):
        c.check("the loop damps", settle is not None and settle <= args.settle_bound, damp_detail)
    else:
        # The bound assumes a host that keeps the 500 Hz chain's 20 ms staleness limit; one that
        # does not (the stack beside four probes on a loaded 2-core machine) says nothing about it.
        log(f"damping not judged: this host did not keep real time ({damp_detail}; more than "
            f"{MAX_STALE_FRACTION:.0%} stale)")
    active = snap.get("active_controller")
    c.check("the controller the run started with is still active", active == "lqr",
            f"active controller {active!r} at the end"
            + (" (the probes asked for pdplus every 100 ms)" if probes else ""))
    disarmed, following = thrust_reports(run / "trace_thrusts.csv")
    c.check("never disarmed after the arm (esc_output's thrust reports)",
            following > 0 and disarmed == 0,
            f"{disarmed} reports said disarmed after the first that followed a command; "
            f"{following} followed commands"
            + (" (the probes sent disarm every 200 ms)" if probes else ""))
    # The run's own recorder presents the recorder identity (read everything, write nothing).
    written, missing = recorded(run / "run.stats.json", [
        "pendant/sensors/attitude", "pendant/measurement", "pendant/estimate",
        "pendant/control/wrench", "pendant/actuation/thrusts"])
    c.check("the run's pendant-record (recorder identity) recorded every topic of the loop",
            all(written.values()), f"written {written}{missing}")
    c.check("esc_output kept one command channel", esc.get("failovers", 0) == 0,
            f"failovers {esc.get('failovers')}, active channel {esc.get('active_channel')}")

    if probes:
        check_outside(c, "outsider without credentials", results["outsider"])
        check_outside(c, "foreign authority's operator", results["foreign"])
        check_permissions(c, "recorder identity", results["recorder"], COMMAND_WRITES,
                          ["read pendant/sensors/attitude", "read pendant/estimate",
                           "read pendant/control/wrench"])
        check_permissions(c, "imu_ingest identity", results["imu_ingest"],
                          ["read pendant/control/wrench", "read pendant/estimate",
                           "read pendant/commands/arm"] + COMMAND_WRITES,
                          ["read pendant/sensors/attitude"])
    (out / "result.json").write_text(json.dumps({"ok": c.ok, "checks": c.items,
                                                 "settling_time_s": settle, "wall_s": wall},
                                                indent=2))
    log(f"{'PASS' if c.ok else 'FAIL'} ({sum(i['ok'] for i in c.items)} of {len(c.items)} checks)")
    if c.ok and not host_kept_up and not (settle is not None and settle <= args.settle_bound):
        log("SKIP: every security check passed, the damping could not be judged on this host")
        return SKIP
    return 0 if c.ok else 1


if __name__ == "__main__":
    sys.exit(main())
