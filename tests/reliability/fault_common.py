"""What the reliability tests share besides the CAN log decoder (canlog.py)."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent


def vehicle_config(out):
    """The stack's config with the vehicle setting esc_output.latch_after_ms: 500 (a watchdog or
    staleness fault lasting longer latches failsafe until an explicit arm; 0 in the shipped config,
    deploy/config/pendant.yaml says why). Written to OUT/vehicle.yaml; returns its path."""
    text = (ROOT / "deploy" / "config" / "pendant.yaml").read_text()
    text, n = re.subn(r"^(  latch_after_ms:) .*$", r"\1 500", text, count=1, flags=re.M)
    assert n == 1, "esc_output.latch_after_ms not found in deploy/config/pendant.yaml"
    p = Path(out) / "vehicle.yaml"
    p.write_text(text)
    return p
