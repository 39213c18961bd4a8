"""The stack description (launch/stack.yaml) turned into the processes of one run.

A run option declared under `options:` becomes a command-line flag (add_options) and is mapped onto
the processes: `args: {process: [...]}` appends arguments, `env: {process|all: {VAR: value}}` sets
environment, and a process with `enabled_by: NAME` / `disabled_by: NAME` runs only with / without
that switch. Templates use str.format names: the run's values (platform, controller, bus_iface,
plant_iface, out) and every option by its name.
"""
from dataclasses import dataclass, field
from pathlib import Path

import yaml

LAUNCH = Path(__file__).resolve().parent.parent
DEFAULT = LAUNCH / "stack.yaml"
VENDORS = ("cyclonedds", "fastdds")


@dataclass
class ProcessSpec:
    name: str
    argv: list
    vendor: str
    env: dict = field(default_factory=dict)
    placement: str = "host"  # host | bus (beside the bus: the bus provider decides where)
    ends_run: bool = False
    beside: bool = False  # a helper beside the stack (the recorder): not in the ready wait


def load(path=DEFAULT):
    """The description as a dict; raises ValueError naming the file and the bad field."""
    desc = yaml.safe_load(Path(path).read_text()) or {}
    procs = desc.get("processes")
    if not isinstance(procs, dict) or not procs:
        raise ValueError(f"{path}: processes: must map names to processes")
    known = {"exe", "args", "placement", "enabled_by", "disabled_by", "ends_run", "env",
             "beside"}
    options = desc.get("options") or {}
    for name, p in procs.items():
        bad = set(p or {}) - known
        if bad:
            raise ValueError(f"{path}: processes.{name}: unknown key(s) {sorted(bad)}")
        for key in ("enabled_by", "disabled_by"):
            if (p or {}).get(key) and p[key] not in options:
                raise ValueError(f"{path}: processes.{name}.{key}: '{p[key]}' is not an option")
    for name, o in options.items():
        for target in list((o or {}).get("args", {})) + list((o or {}).get("env", {})):
            if target != "all" and target not in procs:
                raise ValueError(f"{path}: options.{name}: no process '{target}'")
    for name, m in (desc.get("vendors") or {}).items():
        if name in VENDORS or "default" not in m or set(m.values()) - set(VENDORS):
            raise ValueError(f"{path}: vendors.{name}: needs a default and vendors in {VENDORS}")
    desc["_path"] = str(path)
    return desc


def dds_choices(desc):
    return list(VENDORS) + list(desc.get("vendors") or {})


def vendor_of(desc, dds, name):
    """The DDS vendor of process `name` under --dds `dds` (a vendor or a map of stack.yaml)."""
    if dds in VENDORS:
        return dds
    m = (desc.get("vendors") or {}).get(dds)
    if m is None:
        raise ValueError(f"--dds: '{dds}': must be one of {', '.join(dds_choices(desc))}")
    return m.get(name, m["default"])


def add_options(parser, desc):
    """One flag per run option (--no-plant, --standby, --initial Q, ...)."""
    for name, o in (desc.get("options") or {}).items():
        o = o or {}
        flag = "--" + name.replace("_", "-")
        if "args" in o or "env" in o:
            parser.add_argument(flag, dest=f"opt_{name}", default=o.get("default"),
                                metavar=o.get("metavar", "VALUE"), help=o.get("help"))
        else:
            parser.add_argument(flag, dest=f"opt_{name}", action="store_true", help=o.get("help"))


def option_values(args, desc):
    return {name: getattr(args, f"opt_{name}", None) for name in (desc.get("options") or {})}


def expand(templates, values):
    """Formats each argument; one whose value is unset (None, False) goes, with its --flag."""
    out = []
    for t in templates:
        t = str(t)
        keys = [k for k in values if "{" + k + "}" in t]
        if any(values[k] is None or values[k] is False for k in keys):
            if out and out[-1].startswith("--"):
                out.pop()
            continue
        out.append(t.format(**values))
    return out


def processes(desc, values, bin_dir):
    """The ProcessSpecs of a run, in start order. values: platform, controller, dds, bus_iface,
    plant_iface, out and every option (option_values)."""
    options = desc.get("options") or {}
    specs = []
    for name, p in desc["processes"].items():
        p = p or {}
        if p.get("enabled_by") and not values.get(p["enabled_by"]):
            continue
        if p.get("disabled_by") and values.get(p["disabled_by"]):
            continue
        templates = list(p.get("args", []))
        env = dict(p.get("env") or {})
        for oname, o in options.items():
            if values.get(oname) in (None, False):
                continue
            templates += (o or {}).get("args", {}).get(name, [])
            for target in ("all", name):
                env.update((o or {}).get("env", {}).get(target, {}))
        argv = [str(Path(bin_dir) / p.get("exe", name))] + expand(templates, values)
        env = {k: str(v).format(**values) for k, v in env.items()}
        specs.append(ProcessSpec(name, argv, vendor_of(desc, values["dds"], name), env,
                                 p.get("placement", "host"), bool(p.get("ends_run")),
                                 bool(p.get("beside"))))
    return specs
