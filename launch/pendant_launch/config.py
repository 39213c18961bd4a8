"""The configuration a run reads: the vehicle's (deploy/config/pendant.yaml) with overlays merged
over it key by key, written once into the run's folder and handed to every process (PENDANT_CONFIG).

The simulation overlay (deploy/config/simulation.yaml, SIMULATION) is merged for simulated runs;
`--vehicle` leaves it out; `--realtime` leaves out its `services` section (the vehicle's real-time
profile stays). A run's own settings (e.g. `latency --rate`) are one more overlay.
"""
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
VEHICLE = ROOT / "deploy" / "config" / "pendant.yaml"
SIMULATION = ROOT / "deploy" / "config" / "simulation.yaml"


def merge(base, over):
    """base with over merged in: mappings key by key (recursively), anything else replaced."""
    out = dict(base or {})
    for key, value in (over or {}).items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = value
    return out


def write(out_dir, base=VEHICLE, overlays=(SIMULATION,), settings=None, name="config.yaml",
          keep=()):
    """Merges base, the overlay files (in their top-level sections named in `keep`, the entries the
    base has stay the base's: --realtime keeps the vehicle's services, while a process only the
    simulation runs keeps the overlay's) and the settings dict; writes OUT/name and returns its
    path."""
    cfg = yaml.safe_load(Path(base).read_text()) or {}
    sources = [str(base)]
    for path in overlays:
        over = yaml.safe_load(Path(path).read_text()) or {}
        for k in keep:
            if isinstance(over.get(k), dict):
                over[k] = {e: v for e, v in over[k].items() if e not in (cfg.get(k) or {})}
        cfg = merge(cfg, over)
        sources.append(str(path) + (f" (the base's {', '.join(keep)} kept)" if keep else ""))
    if settings:
        cfg = merge(cfg, settings)
        sources.append("the run's settings")
    path = Path(out_dir) / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("# merged by pendant_launch from " + ", ".join(sources) + "\n"
                    + yaml.safe_dump(cfg, sort_keys=False))
    return path
