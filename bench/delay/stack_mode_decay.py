#!/usr/bin/env python3
"""The second pendulum mode (4.86 Hz) in the whole stack: `pendant sim` with PD+ (and LQR for
reference) on pt and ma for 60 s, then tools/offline/mode_decay.py on plant_sim's true state
(timeseries.csv): the envelope of q4/q5 at the mode's frequency after the run settled, its time
constant (issue 22's bound: <= 5 s) and the floor the sensor noise keeps excited. Writes
bench/results/stack_mode_decay.json.

    bench/delay/stack_mode_decay.py [--bus none] [--platforms pt,ma] [--laws pdplus,lqr]
        [--duration 60]
"""
import argparse
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402

sys.path.insert(0, str(common.ROOT / "tools" / "offline"))
import mode_decay  # noqa: E402

# Debian's interpreter (the launcher needs its PyYAML and matplotlib), as the launcher runs itself.
PYTHON = "/usr/bin/python3" if Path("/usr/bin/python3").exists() else sys.executable
BOUND_S = 5.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(common.ROOT / "build" / "release" / "bin"))
    ap.add_argument("--bus", default="none")
    ap.add_argument("--platforms", default="pt,ma")
    ap.add_argument("--laws", default="pdplus,lqr")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--out", default=str(common.ROOT / "out" / "stack_mode_decay"))
    ap.add_argument("--result",
                    default=str(common.ROOT / "bench" / "results" / "stack_mode_decay.json"))
    args = ap.parse_args()
    os.environ.setdefault("PENDANT_DOMAIN", "207")
    env = dict(os.environ, PYTHONPATH=str(common.ROOT / "launch"))
    rows = []
    for platform in args.platforms.split(","):
        for law in args.laws.split(","):
            out = Path(args.out) / f"{platform}-{law}-{args.bus}"
            print(f"== {platform} {law} on bus {args.bus}: {common.uptime()}", flush=True)
            cmd = [PYTHON, "-m", "pendant_launch", "sim", "--platform", platform, "--controller",
                   law, "--swap-at", "0", "--bus", args.bus, "--duration", str(args.duration),
                   "--no-record", "--bin", args.bin, "--out", str(out)]
            rc = subprocess.run(cmd, cwd=common.ROOT, env=env).returncode
            res = mode_decay.analyse(str(out / "timeseries.csv")) if rc == 0 else {}
            tau = res.get("time_constant_s")
            verdict = ("run failed" if rc != 0 else "never settled" if not res.get("settled")
                       else "pass" if tau is not None and tau <= BOUND_S else
                       f"FAIL: {res.get('why', 'over the bound')}")
            rows.append([platform, law, args.bus,
                         round(res["after_s"], 2) if res.get("after_s") is not None else None,
                         round(1e3 * res["amplitude_at_after_rad"], 2)
                         if res.get("amplitude_at_after_rad") is not None else None,
                         round(1e3 * res["floor_rad"], 2) if res.get("floor_rad") is not None
                         else None,
                         round(tau, 2) if tau is not None else None, verdict])
            print(f"   -> {rows[-1]}", flush=True)
    notes = [f"pendant sim --swap-at 0 --duration {args.duration:g} (one law throughout) from the "
             "paper's q0 = (0.15, 0.2, 0.2, 0, 0) rad with the shipped presets (delay_robust); "
             "plant_sim's true state, its sensor noise on.",
             "Envelope: complex demodulation of q4 and q5 at 4.86 Hz over whole periods (about "
             "1 s), the larger of the two; time constant: from the settling time until the envelope "
             "has fallen to floor + (A0 - floor) / e, floor = the median envelope of the run's last "
             "quarter (tools/offline/mode_decay.py). 0 s: already at the floor when the run "
             f"settled. Bound (issue 22): <= {BOUND_S:g} s for PD+ on pt and ma.",
             common.uptime()]
    common.write_result(
        args.result, "stack_mode_decay",
        "The second pendulum mode's decay in the stack (60 s runs)",
        f"bench/delay/stack_mode_decay.py --bus {args.bus} --platforms {args.platforms} "
        f"--laws {args.laws}",
        [{"caption": "Second mode (4.86 Hz) after settling, whole stack",
          "columns": ["platform", "law", "bus", "settled at s", "envelope there mrad",
                      "floor mrad", "time constant s", "verdict"],
          "rows": rows}],
        notes, uml=args.bus == "guest")


if __name__ == "__main__":
    main()
