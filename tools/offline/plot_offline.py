#!/usr/bin/python3
"""Figures for pendant-offline runs (run with Debian's /usr/bin/python3, which has matplotlib).

  plot_offline.py DIR                      one run: DIR/{joint_angles,wrenches,thrusts,energy}.png
  plot_offline.py --compare OUT DIR...     overlay runs (e.g. od, pt, ma under one controller) like
                                           the paper's figures: OUT/compare_{joints,wrenches,energy}.png
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

WRENCH = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]
WRENCH_UNIT = ["N", "N", "N", "N m", "N m", "N m"]


def load(run_dir):
    with open(os.path.join(run_dir, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    cols = {k: [float(r[k]) for r in rows] for k in rows[0]}
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    return cols, summary


def label(summary):
    return "%s / %s" % (summary["platform"].upper(), summary["controller"])


def plot_run(run_dir):
    c, s = load(run_dir)
    t = c["t_s"]
    title = label(s)

    fig, axes = plt.subplots(5, 1, sharex=True, figsize=(7, 8))
    for i, ax in enumerate(axes):
        ax.plot(t, c["q%d" % (i + 1)], label="true")
        if "qh1" in c:
            ax.plot(t, c["qh%d" % (i + 1)], "--", lw=0.8, label="EKF estimate")
        ax.set_ylabel("q%d [rad]" % (i + 1))
        ax.grid(True, alpha=0.3)
    if "qh1" in c:
        axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title("Joint angles, " + title)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "joint_angles.png"), dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(6, 1, sharex=True, figsize=(7, 9))
    for i, ax in enumerate(axes):
        ax.plot(t, c["cmd_" + WRENCH[i]], label="commanded")
        ax.plot(t, c["app_" + WRENCH[i]], "--", label="produced by rotors")
        ax.set_ylabel("%s [%s]" % (WRENCH[i], WRENCH_UNIT[i]))
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title("Body wrench, " + title)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "wrenches.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    for i in range(s["rotor_count"]):
        ax.plot(t, c["F%d" % (i + 1)], label="F%d" % (i + 1), lw=0.9)
    ax.axhline(s["max_thrust_n"], color="k", ls=":", lw=0.8, label="F_max")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("thrust [N]")
    ax.set_title("Motor thrusts, " + title)
    ax.legend(ncol=5, fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "thrusts.png"), dpi=110)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    a1.plot(t, c["energy_hat"])
    a1.set_ylabel("E-hat (cumulative)")
    a1.set_title("Actuation energy estimate and pendulum energy, " + title)
    a2.plot(t, c["energy_j"])
    a2.set_ylabel("mechanical energy [J]")
    a2.set_xlabel("t [s]")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "energy.png"), dpi=110)
    plt.close(fig)


def plot_compare(out_dir, run_dirs):
    os.makedirs(out_dir, exist_ok=True)
    runs = [load(d) for d in run_dirs]
    fig, axes = plt.subplots(5, 1, sharex=True, figsize=(7, 8))
    for c, s in runs:
        for i, ax in enumerate(axes):
            ax.plot(c["t_s"], c["q%d" % (i + 1)], label=s["platform"].upper(), lw=0.9)
    for i, ax in enumerate(axes):
        ax.set_ylabel("q%d [rad]" % (i + 1))
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncol=3)
    axes[0].set_title("Joint angles (%s)" % runs[0][1]["controller"])
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "compare_joints.png"), dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(6, 1, sharex=True, figsize=(7, 9))
    for c, s in runs:
        for i, ax in enumerate(axes):
            ax.plot(c["t_s"], c["cmd_" + WRENCH[i]], label=s["platform"].upper(), lw=0.9)
    for i, ax in enumerate(axes):
        ax.set_ylabel("%s [%s]" % (WRENCH[i], WRENCH_UNIT[i]))
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncol=3)
    axes[0].set_title("Commanded wrenches (%s)" % runs[0][1]["controller"])
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "compare_wrenches.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    for c, s in runs:
        ax.plot(c["t_s"], c["energy_hat"], label="%s  E-hat = %.2f" % (s["platform"].upper(), s["energy_hat"]))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("E-hat (cumulative)")
    ax.set_title("Energy consumption estimate (%s)" % runs[0][1]["controller"])
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "compare_energy.png"), dpi=110)
    plt.close(fig)


def main(argv):
    if len(argv) >= 3 and argv[0] == "--compare":
        plot_compare(argv[1], argv[2:])
    elif len(argv) == 1:
        plot_run(argv[0])
    else:
        sys.stderr.write(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
