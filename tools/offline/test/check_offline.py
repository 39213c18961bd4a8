#!/usr/bin/python3
"""End-to-end checks of pendant-offline: check_offline.py PENDANT_OFFLINE OUT_DIR.

Invariants checked on every platform/controller pair (short runs): exit status, every summary key
of issue 3 section 5 with the right shape, thrusts within [0, F_max] in the CSV, sorted open-loop
modes, full controllability, a stable LQR closed loop. From the paper's initial condition pt/lqr must
settle (|q_i| < 0.01 rad to the end) by 6.0 s: measured 4.03 s on the reference run (margin 1.5x;
the slow closed-loop pair has real part -0.72 1/s). Under LQR all three platforms damp the
swing in 15 s and pt, ma spend less E-hat than od (the paper's qualitative result). With --estimator ekf the same run must
settle by 6 s with a small estimation error. Bad arguments and configs must fail with a
message naming the field and value.
"""
import csv
import json
import os
import subprocess
import sys

EXE, OUT = sys.argv[1], sys.argv[2]
FAILURES = []
KEYS = ["platform", "controller", "dt_control_s", "settling_time_s", "max_abs_q_rad", "iae_q",
        "energy_hat", "saturated_fraction", "peak_thrust_n", "open_loop_modes_hz",
        "closed_loop_eigenvalues", "controllability_rank"]


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what)


def run(args):
    return subprocess.run([EXE] + args, capture_output=True, text=True)


def summary_of(d):
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


for platform in ("od", "pt", "ma"):
    for controller in ("lqr", "pdplus"):
        tag = "%s/%s" % (platform, controller)
        d = os.path.join(OUT, "%s-%s" % (platform, controller))
        p = run(["--platform", platform, "--controller", controller, "--duration", "3", "--out", d])
        check(p.returncode == 0, tag + ": exit %d %s" % (p.returncode, p.stderr))
        if p.returncode != 0:
            continue
        s = summary_of(d)
        for k in KEYS:
            check(k in s, tag + ": key " + k)
        check(s["platform"] == platform and s["controller"] == controller, tag + ": names")
        check(s["dt_control_s"] == 0.002, tag + ": 500 Hz control")
        check(len(s["max_abs_q_rad"]) == 5 and len(s["iae_q"]) == 5, tag + ": 5 joints")
        check(abs(s["max_abs_q_rad"][1] - 0.2) < 1e-12 or s["max_abs_q_rad"][1] > 0.2,
              tag + ": max |q2| includes the initial 0.2 rad")
        check(all(v >= 0 for v in s["iae_q"]), tag + ": iae >= 0")
        check(s["energy_hat"] > 0, tag + ": E-hat > 0")
        check(0 <= s["saturated_fraction"] <= 1, tag + ": saturated fraction in [0, 1]")
        check(0 < s["peak_thrust_n"] <= 9.0, tag + ": peak thrust within (0, 9] N")
        modes = s["open_loop_modes_hz"]
        check(modes == sorted(modes) and len(modes) >= 2 and modes[0] > 0, tag + ": sorted modes")
        check(s["controllability_rank"] == 10, tag + ": controllable")
        check(s["allocation_status_counts"]["iteration_limit"] == 0, tag + ": allocator converged")
        check(s["nonfinite_wrench_count"] == 0 and s["nonfinite_state_count"] == 0, tag + ": finite")
        check(all(len(e) == 2 for e in s["closed_loop_eigenvalues"]), tag + ": [re, im] pairs")
        if controller == "lqr":
            check(all(e[0] < 0 for e in s["closed_loop_eigenvalues"]), tag + ": stable LQR")
        with open(os.path.join(d, "timeseries.csv")) as f:
            rows = list(csv.DictReader(f))
        n = {"od": 8, "pt": 6, "ma": 4}[platform]
        check(len(rows) == 1501, tag + ": 1501 samples for 3 s at 500 Hz")
        thrusts = [float(r["F%d" % (i + 1)]) for r in rows for i in range(n)]
        check(min(thrusts) >= 0.0 and max(thrusts) <= 9.0, tag + ": thrusts within [0, 9] N")
        check("F%d" % (n + 1) not in rows[0], tag + ": rotor count")

# Settling of pt/lqr from the paper's initial condition (the default --initial).
d = os.path.join(OUT, "pt-lqr-settle")
p = run(["--platform", "pt", "--controller", "lqr", "--duration", "8", "--out", d])
check(p.returncode == 0, "settle run exit")
if p.returncode == 0:
    s = summary_of(d)
    check(s["initial_q_rad"] == [0.15, 0.2, 0.2, 0.0, 0.0], "paper initial condition by default")
    check(s["settling_time_s"] is not None and s["settling_time_s"] <= 6.0,
          "pt/lqr settles by 6 s: %s" % s["settling_time_s"])
    check(s["mechanical_energy_final_j"] < 0.01 * s["mechanical_energy_initial_j"], "energy damped")

# The paper's qualitative result (section V-A): under LQR from its initial condition all three
# platforms damp the swing within the 15 s, and pt and ma spend less E-hat than od.
ehat = {}
for platform in ("od", "pt", "ma"):
    d = os.path.join(OUT, "paper-%s-lqr" % platform)
    p = run(["--platform", platform, "--controller", "lqr", "--duration", "15", "--out", d])
    check(p.returncode == 0, "paper run exit " + platform)
    if p.returncode == 0:
        s = summary_of(d)
        check(s["settling_time_s"] is not None, platform + ": damped within 15 s")
        ehat[platform] = s["energy_hat"]
if len(ehat) == 3:
    check(ehat["pt"] < ehat["od"] and ehat["ma"] < ehat["od"], "pt, ma cheaper than od: %s" % ehat)

# The controller on the EKF estimate from the simulated sensors: still settles, and the estimate is
# good (RMS of q - q_hat below 0.01 rad per joint; measured 0.001-0.0025 rad with seed 1).
d = os.path.join(OUT, "pt-lqr-ekf")
p = run(["--platform", "pt", "--controller", "lqr", "--estimator", "ekf", "--duration", "8", "--out", d])
check(p.returncode == 0, "ekf run exit: " + p.stderr)
if p.returncode == 0:
    s = summary_of(d)
    check(len(s.get("estimation_rms", [])) == 5, "estimation_rms per joint")
    check(all(0 < v < 0.01 for v in s.get("estimation_rms", [1])), "estimation rms < 0.01 rad")
    check(s["settling_time_s"] is not None and s["settling_time_s"] <= 6.0,
          "pt/lqr on the estimate settles by 6 s: %s" % s["settling_time_s"])

# --initial and --plot.
d = os.path.join(OUT, "plot")
p = run(["--platform", "ma", "--controller", "lqr", "--duration", "1", "--initial", "0.1,0,0,0,0",
         "--out", d, "--plot"])
check(p.returncode == 0, "plot run exit: " + p.stderr)
if p.returncode == 0:
    check(summary_of(d)["initial_q_rad"] == [0.1, 0, 0, 0, 0], "--initial honoured")
    for png in ("joint_angles.png", "wrenches.png", "thrusts.png", "energy.png"):
        check(os.path.getsize(os.path.join(d, png)) > 1000, png)

# Errors.
def expect_error(args, needles, what):
    p = run(args + ["--out", os.path.join(OUT, "err")])
    check(p.returncode != 0, what + ": non-zero exit")
    for needle in needles:
        check(needle in p.stderr, what + ": message has %r: %s" % (needle, p.stderr.strip()))


base = ["--platform", "pt", "--controller", "lqr", "--duration", "1"]
expect_error(["--platform", "xx", "--controller", "lqr"], ["xx"], "unknown platform")
expect_error(base + ["--initial", "0.1,0.2"], ["--initial", "0.1,0.2"], "short --initial")
expect_error(base + ["--initial", "0.1,a,0,0,0"], ["'a'"], "non-numeric --initial")
expect_error(base + ["--estimator", "kalman"], ["kalman"], "unknown estimator")
os.makedirs(OUT, exist_ok=True)
bad_key = os.path.join(OUT, "bad_key.yaml")
with open(bad_key, "w") as f:
    f.write("allocation:\n  max_thrust: 9\n")
expect_error(base + ["--config", bad_key], ["bad_key.yaml", "max_thrust"], "unknown config key")
bad_mass = os.path.join(OUT, "bad_mass.yaml")
with open(bad_mass, "w") as f:
    f.write("model:\n  mass_kg: -4\n")
expect_error(base + ["--config", bad_mass], ["bad_mass.yaml", "mass_kg", "-4"], "negative mass")
bad_dt = os.path.join(OUT, "bad_dt.yaml")
with open(bad_dt, "w") as f:
    f.write("simulation:\n  dt_physics_s: 0.0015\n")
expect_error(base + ["--config", bad_dt], ["dt_physics_s", "0.0015"], "non-dividing physics step")

print("%d failure(s)" % len(FAILURES))
sys.exit(1 if FAILURES else 0)
