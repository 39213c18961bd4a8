#!/usr/bin/python3
"""Reproduces the paper's platform comparison (section V-A) with pendant-offline.

  compare_platforms.py PENDANT_OFFLINE OUT_DIR [--duration 15] [--no-plot]

Runs od/pt/ma under lqr and pdplus from q = [0.15, 0.2, 0.2, 0, 0] (the executable's default), plus
the omnidirectional rotors driven by the pt controller (3D law [Fx, Fy, Mz], "--controller-platform
pt"), which separates the effect of the rotor geometry from that of a 6D control law. Writes
OUT_DIR/comparison.json and comparison.md (E-hat, reductions vs od, settling, peaks, total wall
time) and overlay figures per controller. E-hat is recomputed from the CSV under two other motor
models (pwm proportional to F, and pwm = 1: the thrust impulse) to show its sensitivity.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def alt_energies(run_dir, rotors, fmax, dt):
    lin, impulse = 0.0, 0.0
    with open(os.path.join(run_dir, "timeseries.csv")) as f:
        for r in csv.DictReader(f):
            for i in range(rotors):
                F = float(r["F%d" % (i + 1)])
                lin += F * (F / fmax) * dt
                impulse += F * dt
    return lin, impulse


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("exe")
    ap.add_argument("out")
    ap.add_argument("--duration", default="15")
    ap.add_argument("--no-plot", action="store_true")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    runs = {}
    wall_six = 0.0
    cases = [(p, c, p) for c in ("lqr", "pdplus") for p in ("od", "pt", "ma")]
    cases += [("od", c, "pt") for c in ("lqr", "pdplus")]
    for platform, controller, cplat in cases:
        name = "%s-%s" % (platform, controller) + ("" if cplat == platform else "-3dlaw")
        d = os.path.join(a.out, name)
        t0 = time.monotonic()
        subprocess.run([a.exe, "--platform", platform, "--controller", controller, "--controller-platform",
                        cplat, "--duration", a.duration, "--out", d], check=True, stdout=subprocess.DEVNULL)
        if cplat == platform:
            wall_six += time.monotonic() - t0
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        s["energy_hat_pwm_linear"], s["thrust_impulse_ns"] = alt_energies(
            d, s["rotor_count"], s["max_thrust_n"], s["dt_control_s"])
        runs[name] = s
    table = []
    for controller in ("lqr", "pdplus"):
        od = runs["od-" + controller]
        od3 = runs["od-%s-3dlaw" % controller]
        for name in ("od-%s" % controller, "pt-%s" % controller, "ma-%s" % controller, "od-%s-3dlaw" % controller):
            s = runs[name]
            red = lambda k: 100.0 * (1.0 - s[k] / od[k])  # noqa: E731
            table.append({
                "run": name, "energy_hat": s["energy_hat"], "reduction_vs_od_percent": red("energy_hat"),
                "reduction_vs_od_3dlaw_percent": 100.0 * (1.0 - s["energy_hat"] / od3["energy_hat"]),
                "reduction_pwm_linear_percent": red("energy_hat_pwm_linear"),
                "reduction_impulse_percent": red("thrust_impulse_ns"),
                "settling_time_s": s["settling_time_s"], "peak_thrust_n": s["peak_thrust_n"],
                "saturated_fraction": s["saturated_fraction"],
                "max_abs_q4_q5_rad": s["max_abs_q_rad"][3:], "wall_time_s": s["wall_time_s"]})
    result = {"duration_s": float(a.duration), "initial_q_rad": runs["od-lqr"]["initial_q_rad"],
              "paper_reduction_percent": {"pt": 50.9, "ma": 52.8},
              "wall_time_six_runs_s": wall_six, "table": table}
    with open(os.path.join(a.out, "comparison.json"), "w") as f:
        json.dump(result, f, indent=2)
    lines = ["| run | E-hat | vs od | vs od, 3D law | vs od (pwm ~ F) | vs od (impulse) | settling s | peak N | sat. frac |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in table:
        st = "never" if r["settling_time_s"] is None else "%.2f" % r["settling_time_s"]
        lines.append("| %s | %.3f | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %s | %.2f | %.3f |" % (
            r["run"], r["energy_hat"], r["reduction_vs_od_percent"], r["reduction_vs_od_3dlaw_percent"],
            r["reduction_pwm_linear_percent"],
            r["reduction_impulse_percent"], st, r["peak_thrust_n"], r["saturated_fraction"]))
    lines.append("")
    lines.append("Six runs (od/pt/ma x lqr/pdplus, %s s each): %.2f s wall in total (incl. process start)." % (
        a.duration, wall_six))
    with open(os.path.join(a.out, "comparison.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    if not a.no_plot:
        for controller in ("lqr", "pdplus"):
            subprocess.run(["/usr/bin/python3", os.path.join(HERE, "plot_offline.py"), "--compare",
                            os.path.join(a.out, "compare-" + controller)] +
                           [os.path.join(a.out, "%s-%s" % (p, controller)) for p in ("od", "pt", "ma")], check=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
