#!/usr/bin/env python3
"""The whole stack on every platform x law x swap direction x bus this machine offers, each run
judged against the offline loop (same config, same EKF, same rotor model): damped within 1.5 x the
offline settling time. Writes bench/results/stack_matrix.json.

    bench/delay/stack_matrix.py [--bin build/release/bin] [--buses none,guest]
        [--platforms od,pt,ma] [--cases lqr,pdplus,lqr-pdplus,pdplus-lqr] [--out out/stack_matrix]

Buses (the launcher's --bus): `none` = DDS only, natively (plant_sim applies esc_output's thrust
reports; no rotor lag); `guest` = esc_output, vcan0 and DroneCAN in the user-mode-linux guest, the
rest natively (needs root and /dev/net/tun); plant_sim's simulated ESCs then apply their 30 ms rotor
lag, so its offline reference runs with --rotor-lag-ms 30.
Each run is tests/integration/stack_test.py (damping or swap scenario), which checks the run's
health, the settling bound and, for swaps, that every command is its law at its estimate.
"""
import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402

SWAP_AT = 1.5  # s after arming: mid-transient, as stack_swap_pt_lqr_pdplus


def offline_settling(args, platform, case, lag_ms, out):
    exe = str(Path(args.bin) / "pendant-offline")
    first, _, second = case.partition("-")
    cmd = [exe, "--stack-config", str(Path(args.config)), "--platform", platform, "--controller",
           first, "--estimator", "ekf", "--duration", str(args.duration), "--rotor-lag-ms",
           str(lag_ms), "--out", str(out)]
    if second:
        cmd += ["--swap-at", str(SWAP_AT), "--swap-to", second]
    subprocess.run(cmd, check=True, capture_output=True)
    return json.loads((out / "summary.json").read_text())["settling_time_s"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(common.ROOT / "build" / "release" / "bin"))
    # The offline reference's control and model sections: the vehicle's, as the stack runs them.
    ap.add_argument("--config", default=str(common.ROOT / "deploy" / "config" / "pendant.yaml"))
    ap.add_argument("--out", default=str(common.ROOT / "out" / "stack_matrix"))
    ap.add_argument("--platforms", default="od,pt,ma")
    ap.add_argument("--cases", default="lqr,pdplus,lqr-pdplus,pdplus-lqr")
    ap.add_argument("--buses", default="none,guest")
    ap.add_argument("--dds", default="cyclonedds")
    ap.add_argument("--duration", type=float, default=15.0)
    ap.add_argument("--factor", type=float, default=1.5)
    ap.add_argument("--result", default=str(common.ROOT / "bench" / "results" / "stack_matrix.json"))
    ap.add_argument("--keep-other-buses", action="store_true",
                    help="keep the result file's rows of the cases not run now")
    args = ap.parse_args()
    os.environ.setdefault("PENDANT_DOMAIN", "231")
    out_root = Path(args.out).resolve()
    rows = []
    kept = []  # --keep-other-buses: the result file's rows, each replaced by its rerun if any
    if args.keep_other_buses and Path(args.result).exists():
        kept = json.loads(Path(args.result).read_text())["tables"][0]["rows"]
    skipped = []
    for bus in args.buses.split(","):
        if bus == "guest" and (os.geteuid() != 0 or not Path("/dev/net/tun").exists()):
            skipped.append("guest: needs root and /dev/net/tun")
            continue
        lag = 30 if bus == "guest" else 0
        for platform in args.platforms.split(","):
            for case in args.cases.split(","):
                name = f"{platform}-{case}-{bus}"
                out = out_root / name
                t_off = offline_settling(args, platform, case, lag, out_root / (name + "-offline"))
                if t_off is None:
                    rows.append([platform, case, bus, "never", "-", "-", "-", "FAIL (offline never damps)"])
                    continue
                bound = round(args.factor * t_off, 2)
                first, _, second = case.partition("-")
                cmd = [sys.executable, str(common.ROOT / "tests" / "integration" / "stack_test.py"),
                       "swap" if second else "damping", "--bin", args.bin,
                       "--recorder", str(Path(args.bin) / "pendant_stack_recorder"),
                       "--out", str(out), "--platform", platform, "--controller", first,
                       "--dds", args.dds, "--duration", str(args.duration),
                       "--settle-bound", str(bound), "--bus", bus]
                if second:
                    cmd += ["--swap-at", str(SWAP_AT), "--swap-to", second]
                print(f"== {name}: offline {t_off:.2f} s, bound {bound} s; {common.uptime()}", flush=True)
                rc = subprocess.run(cmd).returncode
                try:
                    res = json.loads((out / "result.json").read_text())
                except (OSError, ValueError):
                    res = {}
                settle = res.get("settling_time_s")
                failed = [c["name"] for c in res.get("checks", []) if not c.get("ok")]
                verdict = "pass" if rc == 0 else ("skipped" if rc == 77 else
                                                  "FAIL: " + "; ".join(failed)[:120])
                lat = res.get("latency") or {}
                rows.append([platform, case, bus, round(t_off, 2), bound,
                             "never" if settle is None else round(settle, 2),
                             lat.get("p50_us", "-") if isinstance(lat, dict) else "-",
                             verdict])
                print(f"   -> {rows[-1]}", flush=True)
    fresh = {tuple(r[:3]): r for r in rows}
    rows = [fresh.pop(tuple(r[:3]), r) for r in kept] + list(fresh.values())
    notes = ["Settling: plant_sim's true state, first time after which every |q_i| < 0.01 rad to "
             "the end, from the arm (the paper's q0 = (0.15, 0.2, 0.2, 0, 0) rad). Offline "
             "reference: pendant-offline --stack-config (same model and control sections) "
             "--estimator ekf, with the guest bus's 30 ms rotor lag where it applies.",
             f"Swaps at {SWAP_AT} s after arming (mid-transient); the offline reference swaps at "
             "the same time.",
             "Latency: sensor sample to the CAN frame (guest bus) or to esc_output's MotorThrusts "
             "publish (DDS only), the run's median; '-' where the run did not report it.",
             "Timing on this shared 2-core VM is noisy; the guest is one emulated CPU (its figures "
             "are an upper bound).", common.uptime()] + skipped
    common.write_result(
        args.result, "stack_matrix",
        "The stack per platform x law x swap x bus: settling against 1.5 x offline",
        "bench/delay/stack_matrix.py --buses none; bench/delay/stack_matrix.py --buses guest "
        "--keep-other-buses",
        [{"caption": "Whole stack (imu_ingest, estimator, controller, esc_output, plant_sim), "
                     f"{args.dds}, {args.duration:g} s runs",
          "columns": ["platform", "law / swap", "bus", "offline settling s", "bound s",
                      "stack settling s", "latency p50 us", "verdict"],
          "rows": rows}],
        notes, uml="guest" in {r[2] for r in rows})


if __name__ == "__main__":
    main()
