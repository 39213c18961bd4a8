#!/usr/bin/python3
"""Bad input at the process boundary, with the real executables (native, no CAN needed).

  bad_input_test.py config --bin DIR --out DIR
      Each service started with a YAML file that has one bad value (a copy of
      deploy/config/pendant.yaml with one line changed) must exit with status 2 before it is
      active, printing "<service>: error: <file>: <field>: <value>: <reason>". Also a YAML syntax
      error, an unknown top-level key, a missing file and an unknown --controller.
  bad_input_test.py controller --bin DIR --out DIR
      A running controller asked by pendantctl for an unknown law refuses it: pendantctl exits 3
      with a clear message naming the request and the law still running, and the active-controller
      topic still says lqr; a valid request (pdplus) is then accepted.
  bad_input_test.py sensors --bin DIR --out DIR
      Real imu_ingest and estimator processes fed by pendant_sensor_injector (see
      sensor_injector.cpp): NaN, Inf, out-of-range, non-unit, duplicate and time-going-backwards
      samples are rejected and counted by imu_ingest, no estimate is ever non-finite, and when the
      velocity stream and then every stream stops, imu_ingest and the estimator say so on the health
      topic (degraded, with the reason) and recover when the streams resume.
"""
import argparse
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fault_common import ROOT, Checklist  # noqa: E402

BASE_CONFIG = ROOT / "deploy" / "config" / "pendant.yaml"

check = Checklist()
failures = check.failures


def variant(out, name, old, new):
    """A copy of the stack's config with the first line matching `old` (regex) replaced."""
    text = BASE_CONFIG.read_text()
    changed, n = re.subn(old, new, text, count=1, flags=re.M)
    if n != 1:  # the test's own setup (not an assert: those vanish under python3 -O)
        raise SystemExit(f"{name}: pattern {old!r} not in {BASE_CONFIG}")
    p = out / f"{name}.yaml"
    p.write_text(changed)
    return p


def run_service(binp, service, config, extra=(), env=None, timeout=30):
    argv = [str(binp / service), "--config", str(config), *extra]
    if service in ("esc_output",):
        argv += ["--can", "vcan0"]
    r = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=timeout,
                       stdin=subprocess.DEVNULL)
    return r.returncode, r.stdout + r.stderr


def cmd_config(args, binp, out, env):
    cases = [
        # service, case name, (pattern, replacement) or None, expected fragments of the message
        ("imu_ingest", "ingest_negative_rate", (r"^  max_rate_radps: 35$", "  max_rate_radps: -35"),
         ["ingest.max_rate_radps", "-35"]),
        ("estimator", "estimator_nan_noise", (r"^estimator: \{\}.*$",
                                              "estimator:\n  velocity_noise_mps: .nan"),
         ["estimator.velocity_noise_mps", ".nan"]),
        ("controller", "control_bad_preset", (r"^    preset: delay_robust$", "    preset: fastest"),
         ["control.lqr.preset", "fastest"]),
        ("esc_output", "esc_zero_timeout", (r"^  command_timeout_ms: 18$", "  command_timeout_ms: 0"),
         ["esc_output.command_timeout_ms", "0"]),
        ("esc_output", "esc_window_above_timeout", (r"^  latch_faults: false$",
                                                    "  latch_faults: false\n  failover_window_ms: 30"),
         ["esc_output.failover_window_ms", "30"]),
        ("plant_sim", "model_negative_mass", (r"^  mass_kg: 4.06$", "  mass_kg: -4.06"),
         ["model.mass_kg", "-4.06"]),
        ("controller", "model_wrong_inertia_length", (r"^  inertia_kgm2: .*$",
                                                      "  inertia_kgm2: [0.0646, 0.0646]"),
         ["model.inertia_kgm2"]),
        ("estimator", "unknown_top_level_key", (r"^platform: pt$", "platform: pt\nplatfrom: od"),
         ["platfrom"]),
        ("imu_ingest", "unknown_service_key", (r"^  imu_ingest: \{realtime: ",
                                               "  imu_ingest: {health_rate_hz: 1000, realtime: "),
         ["services.imu_ingest.health_rate_hz", "1000"]),
        ("esc_output", "bad_platform", (r"^platform: pt$", "platform: hexacopter"),
         ["platform", "hexacopter"]),
        ("controller", "yaml_syntax_error", (r"^model: .*$", "model: [unclosed"), ["yaml"]),
    ]
    for service, name, change, expect in cases:
        cfg = variant(out, name, *change)
        code, text = run_service(binp, service, cfg, env=env)
        first = text.strip().splitlines()[-1] if text.strip() else ""
        ok = (code == 2 and f"{service}: error:" in text and str(cfg) in text
              and all(e.lower() in text.lower() for e in expect) and " active on " not in text)
        check(ok, f"{service} / {name}: exit {code}: {first}")
    # A file that does not exist.
    code, text = run_service(binp, "estimator", out / "missing.yaml", env=env)
    check(code == 2 and "missing.yaml" in text, f"estimator / missing file: exit {code}: "
          f"{text.strip().splitlines()[-1] if text.strip() else ''}")
    # An unknown controller on the command line: refused at start, listing the valid names.
    code, text = run_service(binp, "controller", BASE_CONFIG, ["--controller", "mpc"], env=env)
    check(code == 2 and "mpc" in text and "lqr" in text and "pdplus" in text,
          f"controller --controller mpc: exit {code}: "
          f"{text.strip().splitlines()[-1] if text.strip() else ''}")


def cmd_controller(args, binp, out, env):
    log = open(out / "controller.log", "w")
    ctl = subprocess.Popen([str(binp / "controller"), "--config", str(BASE_CONFIG), "--platform",
                            "pt", "--controller", "lqr"], env=env, stdout=log,
                           stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    try:
        pctl = [str(binp / "pendantctl")]
        w = subprocess.run(pctl + ["wait", "--ready", "controller", "--timeout", "30"], env=env,
                           capture_output=True, text=True, timeout=60)
        check(w.returncode == 0, f"controller active (pendantctl wait: {w.returncode})")
        r = subprocess.run(pctl + ["controller", "mpc"], env=env, capture_output=True, text=True,
                           timeout=60)
        msg = (r.stderr + r.stdout).strip()
        check(r.returncode == 3, f"pendantctl controller mpc refused: exit {r.returncode}: {msg}")
        check("mpc" in msg and "still running: lqr" in msg,
              "the refusal names the request and the law still running")
        snap = out / "snapshot.json"
        subprocess.run(pctl + ["snapshot", "--out", str(snap), "--listen", "1.0"], env=env,
                       timeout=60, check=False)
        try:
            j = json.loads(snap.read_text()) or {}
        except (OSError, ValueError):
            j = {}
        check(j.get("active_controller") == "lqr",
              f"active controller after the refusal: {j.get('active_controller')}")
        counters = j.get("services", {}).get("controller", {}).get("counters", {})
        check(counters.get("refused_switches", 0) >= 1,
              f"controller health counts the refusal: refused_switches = "
              f"{counters.get('refused_switches')}")
        check(ctl.poll() is None, "the controller is still running")
        r = subprocess.run(pctl + ["controller", "pdplus"], env=env, capture_output=True,
                           text=True, timeout=60)
        check(r.returncode == 0 and "pdplus" in r.stdout,
              f"a valid request still works: exit {r.returncode}: {r.stdout.strip()}")
    finally:
        ctl.send_signal(signal.SIGTERM)
        try:
            code = ctl.wait(timeout=20)
        except subprocess.TimeoutExpired:
            ctl.kill()
            code = ctl.wait()
    check(code == 0, f"controller stopped cleanly (status {code})")


def cmd_sensors(args, binp, out, env):
    procs = []
    for svc in ("imu_ingest", "estimator"):
        log = open(out / f"{svc}.log", "w")
        procs.append(subprocess.Popen([str(binp / svc), "--config", str(BASE_CONFIG)], env=env,
                                      stdout=log, stderr=subprocess.STDOUT,
                                      stdin=subprocess.DEVNULL))
    try:
        result_path = out / "sensors.json"
        r = subprocess.run([str(binp / "pendant_sensor_injector"), "--out", str(result_path)],
                           env=env, timeout=90)
        check(r.returncode == 0, f"sensor injector ran (status {r.returncode})")
        if r.returncode != 0:
            return
        res = json.loads(result_path.read_text())
    finally:
        for p in procs:
            p.send_signal(signal.SIGTERM)
        codes = []
        for p in procs:
            try:
                codes.append(p.wait(timeout=20))
            except subprocess.TimeoutExpired:
                p.kill()
                codes.append(p.wait())
    check(codes == [0, 0], f"imu_ingest and estimator ran through it and stopped cleanly {codes}")
    check(res["estimates"] > 500 and res["non_finite_estimates"] == 0,
          f"{res['estimates']} estimates, {res['non_finite_estimates']} with a non-finite number")
    sent, c = res["bad_sent"], res["counters"].get("imu_ingest", {})
    print(f"bad samples sent: {sent}")
    print(f"imu_ingest counters: {c}")
    # The sensor topics keep only the newest sample (KEEP_LAST 1), so a bad sample written right
    # after a good one may replace it unseen: each kind must be rejected at least once and never
    # more often than sent.
    for counter, kinds in (("non_finite", ["attitude_non_finite", "velocity_non_finite"]),
                           ("out_of_range", ["attitude_out_of_range", "velocity_out_of_range"]),
                           ("not_unit_quat", ["attitude_not_unit"]),
                           ("duplicate", ["attitude_duplicate", "velocity_duplicate"]),
                           ("time_backwards", ["attitude_backwards", "velocity_backwards"])):
        n, limit = c.get(counter, 0), sum(sent.get(k, 0) for k in kinds)
        check(1 <= n <= limit, f"imu_ingest rejected and counted {counter}: {n} (sent {limit})")
    ph = {p["name"]: p["health"] for p in res["phases"]}

    def health(phase, svc):
        h = ph.get(phase, {}).get(svc, {})
        return h.get("degraded"), h.get("last_error", "")

    for phase in ("good", "resumed"):
        for svc in ("imu_ingest", "estimator"):
            d, e = health(phase, svc)
            check(d is False, f"{phase}: {svc} healthy (degraded {d})")
    expect = {("velocity_stopped", "imu_ingest"): "velocity unavailable",
              ("velocity_stopped", "estimator"): "velocity missing",
              ("all_stopped", "imu_ingest"): "attitude and velocity unavailable",
              ("all_stopped", "estimator"): "no measurement"}
    for (phase, svc), words in expect.items():
        d, e = health(phase, svc)
        check(d is True and words in e, f"{phase}: {svc} degraded: '{e}'")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario", choices=["config", "controller", "sensors"])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--domain", default="153")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env["PENDANT_DOMAIN"] = args.domain
    env.pop("PENDANT_CONFIG", None)
    t0 = time.monotonic()
    scenarios = {"config": cmd_config, "controller": cmd_controller, "sensors": cmd_sensors}
    scenarios[args.scenario](args, Path(args.bin), out, env)
    print(f"{len(failures)} failure(s), {time.monotonic() - t0:.1f} s")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
