"""What security_test.py and multihost_test.py share: the named checks, the wire values of
MotorThrusts.zero_reason (read from idl/), the launcher's percentile and the recorder's per-topic
counts."""
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "idl" / "gen"))
sys.path.insert(0, str(ROOT / "launch"))
from pendant_idlgen import wire_enums  # noqa: E402  plant_sim's traces hold the wire value
from pendant_launch.analysis import percentile  # noqa: E402,F401  the one definition (launch/)

ZERO_REASON = wire_enums()["ZeroReason"]
ZERO_NONE = ZERO_REASON["ZERO_NONE"]
ZERO_DISARMED = ZERO_REASON["ZERO_DISARMED"]


class Checks:
    """Named checks, each printed as it is made; ok when there is one and all passed."""

    def __init__(self, prefix):
        self.prefix = prefix
        self.items = []

    def log(self, msg):
        print(f"[{self.prefix}] {msg}", flush=True)

    def check(self, name, ok, detail):
        self.items.append({"check": name, "ok": bool(ok), "detail": detail})
        self.log(f"{'PASS' if ok else 'FAIL'} {name}: {detail}")
        return ok

    @property
    def ok(self):
        return bool(self.items) and all(i["ok"] for i in self.items)


def recorded(stats, topics):
    """({topic: messages pendant-record wrote}, a note naming the stats file when it is missing)
    from the recorder's --stats JSON."""
    channels = json.loads(stats.read_text()).get("channels", {}) if stats.exists() else {}
    written = {t: channels.get(t, {}).get("written", 0) for t in topics}
    return written, "" if stats.exists() else f" ({stats} missing: see the recorder's log)"
