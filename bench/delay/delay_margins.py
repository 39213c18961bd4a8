#!/usr/bin/env python3
"""Delay margins of every platform x law x preset on the offline loop (pendant-offline
--delay-sweep), without and with the simulated ESCs' 30 ms rotor lag; writes
bench/results/delay_margins.json.

    bench/delay/delay_margins.py [--bin build/release/bin] [--out out/delay] [--max-ms 60]
"""
import argparse
import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(common.ROOT / "build" / "release" / "bin"))
    ap.add_argument("--out", default=str(common.ROOT / "out" / "delay_margins"))
    ap.add_argument("--max-ms", type=float, default=60.0)
    ap.add_argument("--result", default=str(common.ROOT / "bench" / "results" / "delay_margins.json"))
    args = ap.parse_args()
    exe = str(Path(args.bin) / "pendant-offline")
    sweeps = {}
    for lag in (0, 30):
        out = Path(args.out) / f"lag{lag}"
        cmd = [exe, "--delay-sweep", "--sweep-max-ms", str(args.max_ms), "--rotor-lag-ms", str(lag),
               "--out", str(out)]
        print("running:", " ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)
        sweeps[lag] = json.loads((out / "delay_sweep.json").read_text())
    rows = []
    by_key = {}
    for lag, sweep in sweeps.items():
        for r in sweep["rows"]:
            by_key.setdefault((r["platform"], r["law"], r["preset"]), {})[lag] = r

    def ms(r):
        if r["margin_ms"] is None:
            return "never damps"
        return f">= {r['margin_ms']:.0f}" if r["margin_is_lower_bound"] else f"{r['margin_ms']:.0f}"

    def sec(v):
        return "never" if v is None else round(v, 2)

    for (plat, law, preset), v in by_key.items():
        a, b = v[0], v[30]
        rows.append([plat, law, preset, sec(a["settling_s"]), ms(a), sec(a["settling_at_20ms_s"]),
                     sec(b["settling_s"]), ms(b), sec(b["settling_at_20ms_s"])])
    print(common.uptime())
    common.write_result(
        args.result, "delay_margins",
        "Delay margins of the control laws (offline loop, nonlinear model, 500 Hz, bounded thrust)",
        f"bench/delay/delay_margins.py --max-ms {args.max_ms:g}",
        [{"caption": "Delay margin = largest transport delay (sensing to actuation, on top of the "
                     "500 Hz sample-and-hold) at which the run from q = (0.15, 0.2, 0.2, 0, 0) rad "
                     "still damps (every |q_i| < 0.01 rad to the end) within 2 x its delay-free "
                     "settling time; 1 ms resolution",
          "columns": ["platform", "law", "preset", "settling s (no lag)", "margin ms (no lag)",
                      "settling s at 20 ms (no lag)", "settling s (30 ms rotor lag)",
                      "margin ms (30 ms rotor lag)", "settling s at 20 ms (30 ms rotor lag)"],
          "rows": rows}],
        ["Offline: no DDS, no estimator (true state), so the figures do not depend on the host's "
         "load. '>= N': still damping at the largest delay tried.",
         "The scan steps 4 ms until a failure, then 1 ms in the last interval: it assumes the runs "
         "fail monotonically in the delay between two coarse points.",
         "Rotor lag: the first-order 30 ms of plant_sim's simulated ESCs (core/motor); natively, "
         "DDS only, plant_sim applies esc_output's thrust reports without it.",
         common.uptime()],
        uml=False)


if __name__ == "__main__":
    main()
