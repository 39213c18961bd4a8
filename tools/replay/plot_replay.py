#!/usr/bin/env python3
"""Draws pendant-replay's comparison: DIR/replay.csv -> DIR/replay_q.png, DIR/replay_wrench.png.

q1..q5 of the replayed estimate against the recorded one, and the replayed wrench command against
the recorded one (the chained pass: the config given to pendant-replay)."""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    d = Path(sys.argv[1])
    rows = list(csv.DictReader(open(d / "replay.csv")))
    t = [float(r["t_s"]) for r in rows]
    fig, axes = plt.subplots(5, 1, sharex=True, figsize=(9, 10))
    for i, ax in enumerate(axes, 1):
        ax.plot(t, [float(r[f"q{i}_recorded"]) for r in rows], label="recorded", lw=1.2)
        ax.plot(t, [float(r[f"q{i}_replayed"]) for r in rows], label="replayed", lw=0.9, ls="--")
        ax.set_ylabel(f"q{i} [rad]")
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("sample time [s]")
    fig.suptitle("estimate: recorded vs replayed")
    fig.tight_layout()
    fig.savefig(d / "replay_q.png", dpi=110)
    fig, axes = plt.subplots(6, 1, sharex=True, figsize=(9, 11))
    for ax, name in zip(axes, ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]):
        pts = [(float(r["t_s"]), float(r[f"{name}_recorded"]), float(r[f"{name}_replayed"]))
               for r in rows if r[f"{name}_recorded"] != ""]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], label="recorded", lw=1.2)
        ax.plot([p[0] for p in pts], [p[2] for p in pts], label="replayed", lw=0.9, ls="--")
        ax.set_ylabel(name + (" [N]" if name[0] == "F" else " [N m]"))
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("sample time [s]")
    fig.suptitle("wrench command: recorded vs replayed")
    fig.tight_layout()
    fig.savefig(d / "replay_wrench.png", dpi=110)
    print(f"wrote {d / 'replay_q.png'}, {d / 'replay_wrench.png'}")


if __name__ == "__main__":
    main()
