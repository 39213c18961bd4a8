#!/usr/bin/env python3
"""pendant-offline with delay (issue 22), end to end on the nonlinear loop:

1. every platform x law of the delay_robust presets damps the paper's initial condition with a
   10 and a 20 ms transport delay (20 ms: the staleness bound of esc_output) within 1.5 x its own
   delay-free settling time; with 20 ms and the simulated ESCs' 30 ms rotor lag on top it still
   damps within a 30 s run (od PD+ is slow there: README);
2. PD+ (delay_robust) on pt and ma: the second pendulum mode's envelope time constant after
   settling is <= 5 s over a 60 s run (mode_decay.py), at 0 and 20 ms;
3. --delay-ms, --rotor-lag-ms appear in summary.json; a negative delay is refused (exit 2).

    check_delay.py PENDANT_OFFLINE OUT_DIR
"""
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
import mode_decay  # noqa: E402

exe, out = sys.argv[1], Path(sys.argv[2])
out.mkdir(parents=True, exist_ok=True)
failures = []


def run(platform, law, delay_ms, lag_ms=0, duration=20, preset="delay_robust", extra=()):
    d = out / f"{platform}-{law}-{preset}-d{delay_ms}-l{lag_ms}-{duration}"
    cmd = [exe, "--platform", platform, "--controller", law, "--preset", preset,
           "--delay-ms", str(delay_ms), "--rotor-lag-ms", str(lag_ms), "--duration", str(duration),
           "--out", str(d), *extra]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        failures.append(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()}")
        return None, d
    return json.loads((d / "summary.json").read_text()), d


def check(name, ok, detail):
    print(f"{'ok  ' if ok else 'FAIL'} {name}: {detail}", flush=True)
    if not ok:
        failures.append(f"{name}: {detail}")


for platform in ("od", "pt", "ma"):
    for law in ("lqr", "pdplus"):
        base, _ = run(platform, law, 0)
        if base is None:
            continue
        t0 = base["settling_time_s"]
        check(f"{platform}/{law} damps without delay", t0 is not None, f"settling {t0} s")
        if t0 is None:
            continue
        check(f"{platform}/{law}: summary has the delay", base.get("delay_ms") == 0
              and base.get("rotor_lag_ms") == 0, f"delay_ms {base.get('delay_ms')}")
        for delay in (10, 20):
            s, _ = run(platform, law, delay)
            if s is None:
                continue
            t = s["settling_time_s"]
            check(f"{platform}/{law} at {delay} ms within 1.5 x {t0:.2f} s",
                  t is not None and t <= 1.5 * t0, f"settling {t} s (bound {1.5 * t0:.2f} s)")
        s, _ = run(platform, law, 20, 30, duration=30)
        if s is not None:
            t = s["settling_time_s"]
            check(f"{platform}/{law} at 20 ms with the 30 ms rotor lag damps", t is not None,
                  f"settling {t} s of a 30 s run")

for platform in ("pt", "ma"):
    for delay in (0, 20):
        s, d = run(platform, "pdplus", delay, duration=60)
        if s is None:
            continue
        res = mode_decay.analyse(str(d / "timeseries.csv"))
        tau = res.get("time_constant_s")
        check(f"{platform}/pdplus at {delay} ms: second mode time constant <= 5 s", tau is not None
              and tau <= 5.0, f"{tau} s (A0 {res.get('amplitude_at_after_rad')}, floor "
              f"{res.get('floor_rad')} rad, after {res.get('after_s')} s)")

p = subprocess.run([exe, "--platform", "pt", "--controller", "lqr", "--delay-ms", "-1", "--out",
                    str(out / "bad")], capture_output=True, text=True)
check("negative delay refused", p.returncode != 0, f"exit {p.returncode}")

print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
