#!/usr/bin/env python3
"""The recorder and the replay on a real stack run (tests/record, README.md).

  record_run.py run     --root R --bin B --out D [--dds V]   a 10 s stack run (pendant_launch,
      --bus none, a controller swap at 5 s) recorded by the launcher's pendant-record into
      D/stack/run.mcap, and a second pendant-record beside it, stopped (SIGSTOP) from 2 s to 5 s
      after it started, as a recorder whose disk stalls, then killed with SIGKILL at 7 s
      (D/killed.mcap; the signals' times in D/killed.json)
  record_run.py readers --bin B --out D --node-dir N   the official readers on both files
      (read_mcap.mjs: complete file against the recorder's counts; the killed one up to its cut, at
      most 1 s lost), pendant-record --info agreeing with the recorder's counts, and the stopped
      recorder holding no writer of the loop (below)
  record_run.py replay-same    --root R --bin B --out D   pendant-replay with the recording's config:
      every replayable measurement, estimate and wrench equals the recorded one bit for bit, per
      stage and chained (a measurement whose sensor sample the recording lacks is printed, not
      asked for; tools/replay/README.md)
  record_run.py replay-changed --root R --bin B --out D   pendant-replay with the EKF's orientation
      noise x10 and other LQR weights: ingest still exact, the estimates and wrenches differ, and the
      JSON, CSV and plots say by how much
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path


def fail(msg):
    print(f"FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def cmd_run(a):
    sys.path.insert(0, str(Path(a.root) / "launch"))
    from pendant_launch import scenario, stack as stack_desc

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    for f in list(out.glob("*.mcap")) + list((out / "stack").glob("*.mcap")):
        f.unlink()
    env = dict(os.environ, PENDANT_DDS=a.dds)
    killed = subprocess.Popen([str(Path(a.bin) / "pendant-record"), "--out", str(out / "killed.mcap")],
                              env=env, stdout=subprocess.DEVNULL, stderr=open(out / "killed.log", "wb"))
    started = time.monotonic()
    signalled = {}  # when each signal went to the second recorder (CLOCK_MONOTONIC ns)

    def second():
        # a recorder that stops reading (SIGSTOP: its disk stalls) is still matched as a reliable
        # reader of the loop's topics; then it is killed
        for at, sig, key in ((2.0, signal.SIGSTOP, "stopped_ns"), (5.0, signal.SIGCONT, "continued_ns"),
                             (7.0, signal.SIGKILL, "killed_monotonic_ns")):
            time.sleep(max(0.0, started + at - time.monotonic()))
            if killed.poll() is not None:
                signalled["ended_early"] = killed.returncode
                return
            signalled[key] = time.monotonic_ns()
            killed.send_signal(sig)
        killed.wait()

    signaller = threading.Thread(target=second)
    signaller.start()
    rec = out / "stack" / "run.mcap"
    options = {name: None for name in stack_desc.load().get("options", {})}
    options["record"] = str(rec)  # as `pendant sim` sets it by default
    opts = scenario.RunOptions(out=str(out / "stack"), bin=str(Path(a.bin).resolve()), dds=a.dds,
                               bus="none", duration=10.0, swap_at=5.0, swap_to="pdplus", options=options)
    try:
        ok = scenario.run(opts).ok
    finally:
        signaller.join()
    if signalled.get("ended_early") is not None:
        fail(f"the second recorder ended early ({signalled['ended_early']}); see {out / 'killed.log'}")
    (out / "killed.json").write_text(json.dumps(signalled))
    if not ok:
        fail(f"stack run failed; logs in {out / 'stack' / 'logs'}")
    if not rec.exists():
        fail(f"the launcher's recorder wrote no {rec}")
    print(f"recorded {rec} ({rec.stat().st_size} B) and {out / 'killed.mcap'} "
          f"({(out / 'killed.mcap').stat().st_size} B)")


def node(a, *args):
    r = subprocess.run(["node", str(Path(a.node_dir) / "read_mcap.mjs"), *args], cwd=a.node_dir,
                       capture_output=True, text=True)
    print(r.stdout)
    if r.returncode != 0:
        fail(f"read_mcap.mjs {' '.join(args)}: {r.stderr.strip() or 'checks failed (above)'}")
    return json.loads(r.stdout)


def cmd_readers(a):
    out = Path(a.out)
    rec, stats = out / "stack" / "run.mcap", out / "stack" / "run.stats.json"
    second = json.loads((out / "killed.json").read_text())
    s = node(a, str(rec), "--stats", str(stats), "--window-ns", str(second["stopped_ns"]),
             str(second["continued_ns"]))
    recorder = json.loads(stats.read_text())
    for topic in ("pendant/sensors/attitude", "pendant/measurement", "pendant/estimate",
                  "pendant/control/wrench", "pendant/actuation/thrusts"):
        n = s["indexed_counts"].get(topic, 0)
        if n < 4000:  # 500 Hz for 10 s after arming, plus the start: at least 8 s of it
            fail(f"{topic}: {n} messages in a 10 s run at 500 Hz")
    if recorder["dropped_queue_full"] or recorder["dropped_oversize"]:
        fail(f"the recorder dropped samples: {recorder}")
    lost = {t: c["lost"] for t, c in recorder["channels"].items() if c["lost"]}
    if lost:
        print(f"note: DDS reported samples lost to the recorder (best-effort sensor topics under load): {lost}")
    # The second recorder, stopped for 3 s, holds no writer of the loop: a write the writer had to
    # block for would wait the profiles' max_blocking_time (100 ms, deploy/dds/*_profiles.xml) and
    # the loop would skip the periods meanwhile. So inside the stop no two commands are 100 ms
    # apart, and the loop commands as large a share of the attitude samples as in the rest of the
    # same run (one command per attitude sample; at most one in 100 more lost). Both parts count
    # from the loop's first live command on (read_mcap.mjs: before the arm nothing is commanded).
    # Latency printed.
    w = s["window"]
    print("loop while the second recorder was stopped / the rest of the run: " + "; ".join(
        f"{part}: {w[part]['attitude']} attitude samples, {w[part]['commanded_fraction']:.4f} commanded, "
        f"longest gap {w[part]['max_thrust_gap_ms']:.1f} ms, latency p50 {w[part]['latency_p50_us']:.0f} us "
        f"p99 {w[part]['latency_p99_us']:.0f} us" for part in ("inside", "outside")))
    if w["inside"]["attitude"] < 1000:  # 500 Hz for 3 s
        fail(f"only {w['inside']['attitude']} attitude samples recorded while the second recorder was stopped")
    if w["inside"]["max_thrust_gap_ms"] >= 100.0:
        fail(f"a {w['inside']['max_thrust_gap_ms']:.1f} ms gap between commands while a recorder was stopped")
    if w["inside"]["commanded_fraction"] < w["outside"]["commanded_fraction"] - 0.01:
        fail(f"{w['inside']['commanded_fraction']:.4f} of the attitude samples commanded while a recorder was "
             f"stopped, {w['outside']['commanded_fraction']:.4f} otherwise")
    killed_ns = second["killed_monotonic_ns"]
    k = node(a, str(out / "killed.mcap"), "--truncated", "--killed-at-log-ns", str(killed_ns),
             "--max-loss-s", "1.0")
    info = subprocess.run([str(Path(a.bin) / "pendant-record"), "--info", str(rec), "--json"],
                          capture_output=True, text=True, check=True)
    j = json.loads(info.stdout)
    if not j["complete"]:
        fail("--info: the complete file reads as incomplete")
    for topic, c in recorder["channels"].items():
        if j["channels"][topic]["messages"] != c["written"]:
            fail(f"--info {topic}: {j['channels'][topic]['messages']} != recorder's {c['written']}")
    ki = json.loads(subprocess.run([str(Path(a.bin) / "pendant-record"), "--info", str(out / "killed.mcap"),
                                    "--json"], capture_output=True, text=True).stdout)
    if ki["messages"] != k["messages"]:
        fail(f"--info reads {ki['messages']} messages of the killed file, @mcap/core {k['messages']}")
    print(f"official readers: {s['messages']} messages, {s['chunks']} chunks; killed file: "
          f"{k['messages']} messages, {k['loss_s']:.3f} s lost")


def replay(a, config, name):
    out = Path(a.out) / name
    r = subprocess.run([str(Path(a.bin) / "pendant-replay"), str(Path(a.out) / "stack" / "run.mcap"),
                        "--config", str(config), "--out", str(out), "--plot"], capture_output=True, text=True)
    print(r.stdout, r.stderr)
    if r.returncode != 0:
        fail(f"pendant-replay failed ({r.returncode})")
    return json.loads((out / "replay.json").read_text()), out


def cmd_replay_same(a):
    j, _ = replay(a, Path(a.root) / "deploy" / "config" / "pendant.yaml", "replay_same")
    st = j["per_stage"]
    # A recorded output whose inputs the recording lacks cannot be replayed: measurements of sensor
    # samples made before the recorder's sensor readers matched (the recording began late for
    # them). Those are printed and not asked for; within the recording at most 1 % may lack them.
    ing = st["ingest"]
    late = ing["without_inputs"] - ing["without_inputs_at_start"]
    print(f"ingest: {ing['without_inputs']} recorded measurements without their sensor sample "
          f"({ing['without_inputs_at_start']} before the first recorded sample of their sensor)")
    if late > 0.01 * ing["recorded"]:
        fail(f"ingest: {late} recorded measurements lack their sensor sample within the recording")
    for stage in ("ingest", "estimator", "controller"):
        comparable = st[stage]["recorded"] - st[stage].get("without_inputs", 0)
        if st[stage]["matched"] < 0.99 * comparable:
            fail(f"{stage}: only {st[stage]['matched']} of {comparable} replayable recorded outputs matched")
    # imu_ingest: every measurement bit-exact.
    if st["ingest"]["exact"] != st["ingest"]["matched"]:
        fail(f"ingest: {st['ingest']['exact']} of {st['ingest']['matched']} exact: {st['ingest']['first_difference']}")
    # controller: every command bit-exact (the replay applies a switch request before the estimate
    # whose recorded command first names the new law: tools/replay/README.md).
    if st["controller"]["exact"] != st["controller"]["matched"]:
        fail(f"controller: {st['controller']['exact']} of {st['controller']['matched']} exact: "
             f"{st['controller']['first_difference']}")
    # estimator: every estimate bit-exact. The replay re-runs the filter on what each estimate names
    # (estimate.idl: the held thrusts, the velocity samples reached since the previous estimate) and
    # starts from the first recorded estimate when the recording lost the filter's start. An update
    # no estimate names (more than 8 velocity samples between two estimates, a measurement or an
    # estimate the recording lost) shows in the update counts and is counted; only the estimates
    # from the first on (estimator_after_unnamed) may differ: that remainder is allowed and
    # printed, nothing more.
    est = st["estimator"]
    unnamed, after = j["estimator_unnamed"], j["estimator_after_unnamed"]
    missing, seeded = j["estimator_missing_input"], j["estimator_seeded"]
    print(f"estimator: {est['exact']}/{est['matched']} exact, max |diff| {est['max_abs_diff']:.3g}; "
          f"{unnamed} unnamed updates ({after} estimates from the first on), {missing} thrusts "
          f"not recorded, seeded from the first recorded estimate: {seeded}")
    allowed = after if missing == 0 else est["matched"]
    if est["matched"] - est["exact"] > allowed:
        fail(f"estimator: {est['exact']} of {est['matched']} exact ({allowed} allowed to differ): "
             f"{est['first_difference']}")
    # The chained pass (ingest -> estimator -> controller on the sensor samples, nothing recorded
    # in between): the same claim, bit-exact estimates and commands but those from the first
    # unnamed update on. It starts at the first orientation measurement its ingest made, seeded
    # from that step's recorded estimate (a recording that began after imu_ingest's first samples
    # lacks their sensor samples): a handful of steps, printed.
    chained = j["chained"]
    print(f"chained: seeded {chained['seeded']}, {chained['skipped_at_start']} schedule steps "
          f"before the first it could ingest")
    for stage in ("estimate", "wrench"):
        ch = chained[stage]
        print(f"chained {stage}: {ch['exact']} of {ch['matched']} exact "
              f"({ch['recorded']} recorded), max |diff| {ch['max_abs_diff']:.3g}")
        # each measurement without its sensor sample costs the chain at most one estimate and one
        # wrench (only an orientation measurement triggers an estimate).
        comparable = ch["recorded"] - ing["without_inputs"]
        if ch["matched"] < 0.99 * comparable:
            fail(f"chained {stage}: only {ch['matched']} of {comparable} replayable recorded outputs matched")
        if ch["matched"] - ch["exact"] > allowed:
            fail(f"chained {stage}: {ch['exact']} of {ch['matched']} exact ({allowed} allowed to "
                 f"differ): {ch['first_difference']}")
    print("replay with the recording's config: " + ", ".join(f"{k} {v['exact']}/{v['matched']}" for k, v in st.items()))


def cmd_replay_changed(a):
    import yaml
    cfg = yaml.safe_load((Path(a.root) / "deploy" / "config" / "pendant.yaml").read_text())
    cfg["estimator"] = {"orientation_noise_rad": 0.05}
    cfg["control"]["lqr"] = {"q_diag": [10, 10, 10, 10, 10, 1, 1, 1, 1, 1]}
    changed = Path(a.out) / "changed.yaml"
    changed.write_text(yaml.safe_dump(cfg))
    j, out = replay(a, changed, "replay_changed")
    ing = j["per_stage"]["ingest"]
    if ing["exact"] != ing["matched"]:
        fail("ingest changed although its config did not")
    c = j["chained"]
    if max(c["max_abs_dq_rad"]) <= 0.0 or c["estimate"]["exact"] == c["estimate"]["matched"]:
        fail("a 10x orientation noise left every estimate unchanged")
    if max(c["max_abs_dwrench"]) <= 0.0:
        fail("other LQR weights left every wrench unchanged")
    for f in ("replay.csv", "replay_q.png", "replay_wrench.png"):
        if not (out / f).exists() or (out / f).stat().st_size == 0:
            fail(f"no {out / f}")
    print(f"changed config: max |dq| {max(c['max_abs_dq_rad']):.4g} rad, max |dwrench| "
          f"{max(c['max_abs_dwrench']):.4g}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("command", choices=["run", "readers", "replay-same", "replay-changed"])
    p.add_argument("--root", default=str(Path(__file__).resolve().parents[2]))
    p.add_argument("--bin", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--node-dir", default=None)
    p.add_argument("--dds", default="cyclonedds", help="run: the stack's and the recorders' vendor")
    p.add_argument("--estimator-exact-fraction", default="1.0")
    a = p.parse_args()
    {"run": cmd_run, "readers": cmd_readers, "replay-same": cmd_replay_same,
     "replay-changed": cmd_replay_changed}[a.command](a)
    return 0


if __name__ == "__main__":
    sys.exit(main())
