"""Shared helpers of the delay benchmarks: the host line, the commit, the results JSON (HELPERS.md
schema: id, title, command, date, commit, host, uml, tables, notes)."""
import datetime
import json
import os
import platform
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def host_line():
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg()
    return (f"{os.cpu_count()} cores, {cpu}, Linux {platform.release()}, "
            f"load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} at the end "
            f"(shared with the other engineers' builds and tests)")


def commit():
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def write_result(path, ident, title, command, tables, notes, uml):
    doc = {"id": ident, "title": title, "command": command,
           "date": datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0).isoformat(),
           "commit": commit(), "host": host_line(), "uml": uml, "tables": tables, "notes": notes}
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {path}")
