"""The stack description (launch/stack.yaml) turned into the processes of one run.

A run option declared under `options:` becomes a command-line flag (add_options) and is mapped onto
the processes: `args: {process: [...]}` appends arguments, `env: {process|all: {VAR: value}}` sets
environment, and a process with `enabled_by: NAME` / `disabled_by: NAME` runs only with / without
that switch. An option with `choices:` may map a value to its own `args`/`env` and a `bus` under
`values: {VALUE: {...}}` (`--fc px4`: other processes' arguments, and no CAN bus); one with
`flag: true` is a bare flag that adds its `args`; `requires: OTHER` refuses it without OTHER. Templates use str.format names: the run's values (platform, controller, bus_iface,
plant_iface, out) and every option by its name. An option with `set_by: bus` is no flag: the run
sets it from the bus provider (scenario.Stack), and it maps onto processes like the others.

A process with `composes: [NAME, ...]` (pendant-composed, `--composed`) runs those processes as
threads of itself when it is enabled: each one's arguments, as it would run alone, become one
`--node "NAME ARGS"` of it, in its place; they share one DDS vendor (a vendor map that splits them is
refused) and their environment. An option with `native_bus: true` keeps esc_output on this host:
--bus guest is refused and auto means vcan, else none.
"""
import shlex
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
    services: list = field(default_factory=list)  # the services it runs (health instance names)


def load(path=DEFAULT):
    """The description as a dict; raises ValueError naming the file and the bad field."""
    desc = yaml.safe_load(Path(path).read_text()) or {}
    procs = desc.get("processes")
    if not isinstance(procs, dict) or not procs:
        raise ValueError(f"{path}: processes: must map names to processes")
    known = {"exe", "args", "placement", "enabled_by", "disabled_by", "ends_run", "env",
             "beside", "composes"}
    options = desc.get("options") or {}
    for name, p in procs.items():
        bad = set(p or {}) - known
        if bad:
            raise ValueError(f"{path}: processes.{name}: unknown key(s) {sorted(bad)}")
        for key in ("enabled_by", "disabled_by"):
            if (p or {}).get(key) and p[key] not in options:
                raise ValueError(f"{path}: processes.{name}.{key}: '{p[key]}' is not an option")
        for member in (p or {}).get("composes") or []:
            if member not in procs or member == name or (procs[member] or {}).get("composes"):
                raise ValueError(f"{path}: processes.{name}.composes: '{member}' is not another "
                                 f"process that composes none")
    for name, o in options.items():
        o = o or {}
        if o.get("set_by", "flag") not in ("flag", "bus"):
            raise ValueError(f"{path}: options.{name}.set_by: '{o['set_by']}': must be flag or bus")
        per_value = o.get("values") or {}
        if set(per_value) - set(o.get("choices") or []):
            raise ValueError(f"{path}: options.{name}.values: {sorted(per_value)} not all in "
                             f"choices {o.get('choices')}")
        for where, m in [("", o)] + [(f".values.{v}", m or {}) for v, m in per_value.items()]:
            for target in list(m.get("args", {})) + list(m.get("env", {})):
                if target != "all" and target not in procs:
                    raise ValueError(f"{path}: options.{name}{where}: no process '{target}'")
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
        if o.get("set_by") == "bus":
            continue
        flag = "--" + name.replace("_", "-")
        if not o.get("flag") and ("args" in o or "env" in o or o.get("choices")):
            # const: the value of the bare flag (a path relative to the repository)
            extra = {"nargs": "?", "const": str(LAUNCH.parent / o["const"])} if "const" in o else {}
            parser.add_argument(flag, dest=f"opt_{name}", default=o.get("default"),
                                choices=o.get("choices"), metavar=o.get("metavar", "VALUE"),
                                help=o.get("help"), **extra)
        else:
            parser.add_argument(flag, dest=f"opt_{name}", action="store_true", help=o.get("help"))


def _mapping(o, value):
    """What option `o` adds for `value`: its own args/env, or those of values[value]."""
    o = o or {}
    return (o.get("values") or {}).get(value) or {} if o.get("values") else o


def bus_of(desc, values, bus):
    """The --bus a run uses: `bus` unless an option's value names one (--fc px4: none); raises
    ValueError when --bus names another. An option with `native_bus` set (--composed) refuses the
    guest bus and makes auto vcan where this host has it, else none."""
    options = desc.get("options") or {}
    for name, o in options.items():
        forced = _mapping(o, values.get(name)).get("bus")
        if forced is None or values.get(name) in (None, False):
            continue
        if bus not in ("auto", forced):
            raise ValueError(f"--bus {bus}: --{name.replace('_', '-')} {values[name]} runs with "
                             f"--bus {forced}")
        bus = forced
        break
    for name, o in options.items():
        if not (o or {}).get("native_bus") or values.get(name) in (None, False):
            continue
        if bus == "guest":
            raise ValueError(f"--bus guest: --{name.replace('_', '-')} runs esc_output in one "
                             f"process with the other services on this host; the guest bus runs "
                             f"it in a guest (use --bus vcan, can:IFACE or none)")
        if bus == "auto":
            from . import bus as buses
            bus = "vcan" if buses.vcan_available() else "none"
    return bus


def option_values(args, desc):
    return {name: getattr(args, f"opt_{name}", None) for name in (desc.get("options") or {})}


def common_env(desc, values):
    """The environment the run options give every process (`env: {all: ...}`): a participant that
    joins the run (the operator's pendantctl) needs it too."""
    env = {}
    for oname, o in (desc.get("options") or {}).items():
        if values.get(oname) not in (None, False):
            env.update((o or {}).get("env", {}).get("all", {}))
    return {k: str(v).format(**values) for k, v in env.items()}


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


def _enabled(p, values):
    return not (p.get("enabled_by") and not values.get(p["enabled_by"])) and \
        not (p.get("disabled_by") and values.get(p["disabled_by"]))


def processes(desc, values, bin_dir):
    """The ProcessSpecs of a run, in start order. values: platform, controller, dds, bus_iface,
    plant_iface, out and every option (option_values)."""
    check_composed(desc, values)
    options = desc.get("options") or {}
    specs = {}
    for name, p in desc["processes"].items():
        p = p or {}
        if not _enabled(p, values):
            continue
        templates = list(p.get("args", []))
        env = dict(p.get("env") or {})
        for oname, o in options.items():
            if values.get(oname) in (None, False):
                continue
            m = _mapping(o, values[oname])
            templates += m.get("args", {}).get(name, [])
            for target in ("all", name):
                env.update(m.get("env", {}).get(target, {}))
        argv = [str(Path(bin_dir) / p.get("exe", name))] + expand(templates, values)
        env = {k: str(v).format(**values) for k, v in env.items()}
        specs[name] = ProcessSpec(name, argv, vendor_of(desc, values["dds"], name), env,
                                  p.get("placement", "host"), bool(p.get("ends_run")),
                                  bool(p.get("beside")), [name])
    for name in list(specs):
        members = [specs.pop(m) for m in desc["processes"][name].get("composes") or []
                   if m in specs]
        if members:
            _compose(specs[name], members, desc["processes"][name], values)
    return list(specs.values())


def check_composed(desc, values):
    """Raises ValueError when --dds (values["dds"], a vendor map) would split the services of an
    enabled composing process (--composed) over two vendors: one process runs one; or when an
    option with `requires: OTHER` (--chain) is given without OTHER."""
    for name, o in (desc.get("options") or {}).items():
        other = (o or {}).get("requires")
        if other and values.get(name) and not values.get(other):
            raise ValueError(f"--{name.replace('_', '-')} needs --{other.replace('_', '-')}")
    for name, p in desc["processes"].items():
        p = p or {}
        if not p.get("composes") or not _enabled(p, values):
            continue
        vendors = {m: vendor_of(desc, values["dds"], m) for m in p["composes"]}
        if len(set(vendors.values())) > 1:
            flag = "--" + str(p.get("enabled_by", name)).replace("_", "-")
            raise ValueError(f"{flag}: --dds {values['dds']} puts " + ", ".join(
                f"{m} on {v}" for m, v in vendors.items()) + "; one process runs one DDS vendor "
                f"(--dds {' or '.join(VENDORS)}, or the services as separate processes)")


def _compose(spec, members, p, values):
    """`spec` (pendant-composed) takes the place of `members`: one --node "NAME ARGS" each."""
    flag = "--" + str(p.get("enabled_by", spec.name)).replace("_", "-")
    for m in members:
        for k, v in m.env.items():
            if spec.env.setdefault(k, v) != v:
                raise ValueError(f"{flag}: {m.name} needs {k}={v}, another of its services "
                                 f"{k}={spec.env[k]}: they cannot share one process")
        spec.argv += ["--node", shlex.join([Path(m.argv[0]).name] + m.argv[1:])]
    spec.vendor = members[0].vendor  # all the same (check_composed)
    spec.services = [s for m in members for s in m.services]
    spec.placement = "bus" if any(m.placement == "bus" for m in members) else spec.placement
