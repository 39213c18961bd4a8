"""A run of the stack: its processes from the description, and the timed run (`pendant sim`, the
tests): start, wait until every process reports active, arm, the timed events, stop.

Events (T s after arming): arm | disarm | controller=NAME | stop=PROC | cont=PROC | kill=PROC
(SIGSTOP / SIGCONT / SIGKILL). --swap-at T is controller=<the other law> at T. Each event's record
in stack.json carries CLOCK_MONOTONIC and CLOCK_REALTIME ns taken just before it (candump's kernel
timestamps are CLOCK_REALTIME) and, for operator commands, when the session wrote it.
"""
import json
import os
import random
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import bus as buses
from . import config, ctl, security, stack
from .supervisor import Process, log, start_all, stop_all, supervise_until

ROOT = Path(__file__).resolve().parents[2]
EVENT_ACTIONS = ("arm", "disarm", "controller=NAME", "stop=PROC", "cont=PROC", "kill=PROC")
SIGNALS = {"stop": signal.SIGSTOP, "cont": signal.SIGCONT, "kill": signal.SIGKILL}


def remote_escs(bus, options):
    """Whether the simulated ESC nodes run beside the bus and plant_sim applies what they decoded
    (stack.yaml remote_escs): on a bus plant_sim does not see, unless --no-esc-nodes."""
    return bus.escs_beside_bus() and not options.get("no_esc_nodes")


def thrusts_from(bus, values):
    """What the thrusts plant_sim applies come from (stack.json `thrusts_from`, the report)."""
    if values.get("no_plant"):
        return None
    if values.get("fc") == "px4":
        return "the simulated PX4's ActuatorMotors"
    if values.get("remote_escs"):
        return (f"the simulated ESC nodes beside esc_output on {bus.iface} (tools/esc_nodes), "
                "decoded from the RawCommand frames")
    if bus.plant_iface() != "none":
        return f"plant_sim's simulated ESC nodes on {bus.plant_iface()}, decoded from the RawCommand frames"
    return "esc_output's MotorThrusts reports (no bus plant_sim sees)"


@dataclass
class RunOptions:
    out: str
    bin: str = str(ROOT / "build" / os.environ.get("PENDANT_PRESET", "release") / "bin")
    platform: str = "pt"
    controller: str = "lqr"
    dds: str = os.environ.get("PENDANT_DDS", "cyclonedds")
    bus: str = "auto"
    duration: float = 20.0
    swap_at: float = 0.0
    swap_to: str = None  # default: the other law
    events: list = field(default_factory=list)
    start_order: str = None
    start_delay: float = 0.0
    start_seed: int = None
    capture: bool = False  # candump -L of the bus into OUT/candump.log
    vehicle: bool = False  # the vehicle configuration without the simulation overlay
    base_config: str = str(config.VEHICLE)
    settings: dict = None  # one more overlay (e.g. latency's rate)
    options: dict = field(default_factory=dict)  # stack.yaml's run options by name
    restart_plant: bool = False  # `up`: plant_sim restarts too
    ready_timeout: float = 30.0
    stack_file: str = str(stack.DEFAULT)
    # Helpers beside the stack (a test's recorder): each is called with the Stack once the bus is
    # set up, before any process starts, and returns something with stop(), called after the run.
    beside: list = field(default_factory=list)


@dataclass
class RunResult:
    ok: bool
    bus: object  # the bus provider (bus/__init__.py)
    config: Path  # the merged configuration the processes read


def other_law(name):
    return {"lqr": "pdplus", "pdplus": "lqr"}[name]


def parse_events(opts):
    """(t_s, action) sorted by t; raises ValueError naming the bad event."""
    events = []
    if opts.swap_at and 0 < opts.swap_at < opts.duration:
        events.append((opts.swap_at, f"controller={opts.swap_to or other_law(opts.controller)}"))
    for spec in opts.events:
        t_text, _, action = spec.partition(":")
        try:
            t_s = float(t_text)
        except ValueError:
            t_s = -1.0
        verb, _, arg = action.partition("=")
        if not 0 <= t_s < opts.duration or verb not in ("arm", "disarm", *SIGNALS, "controller") \
                or (verb in ("arm", "disarm")) != (arg == ""):
            raise ValueError(f"--event: '{spec}': must be T:ACTION with 0 <= T < --duration and "
                             f"ACTION one of {', '.join(EVENT_ACTIONS)}")
        events.append((t_s, action))
    return sorted(events, key=lambda e: e[0])


def start_order(spec, procs, seed=None):
    """Names comma-separated (each once), `reverse` or `random` (seeded); default as described."""
    if not spec:
        return list(procs)
    if spec == "reverse":
        return list(reversed(procs))
    if spec == "random":
        order = list(procs)
        random.Random(seed).shuffle(order)
        return order
    by_name = {p.name: p for p in procs}
    names = [n for n in spec.split(",") if n]
    if sorted(names) != sorted(by_name):
        raise ValueError(f"--start-order: '{spec}': must name each of {', '.join(by_name)} once")
    return [by_name[n] for n in names]


class Stack:
    """The processes, bus and configuration of one run (timed or `up`)."""

    def __init__(self, opts, out_dir, log_dir, plant_out=None):
        self.opts = opts
        self.desc = stack.load(opts.stack_file)
        esc_vendor = stack.vendor_of(self.desc, opts.dds, "esc_output")
        self.bus = buses.resolve(stack.bus_of(self.desc, opts.options, opts.bus), esc_vendor)
        overlays = () if opts.vehicle else (config.SIMULATION,)
        security.prepare(opts, log)  # --secure: one vendor, the folder (security.py)
        keep = ("services",) if opts.options.get("realtime") else ()  # --realtime
        self.config = config.write(out_dir, opts.base_config, overlays, opts.settings, keep=keep)
        record = opts.options.get("record")
        values = dict(opts.options, platform=opts.platform, controller=opts.controller,
                      dds=opts.dds, bus_iface=self.bus.iface, plant_iface=self.bus.plant_iface(),
                      out=str(plant_out) if plant_out else None,
                      record_stats=record_stats(record))
        # Values of the bus (stack.yaml `set_by: bus`): the ESC nodes beside a bus plant_sim does
        # not see, unless --no-esc-nodes (then plant_sim applies esc_output's thrust reports).
        values["remote_escs"] = remote_escs(self.bus, values)
        self.thrusts_from = thrusts_from(self.bus, values)
        self.specs = stack.processes(self.desc, values, opts.bin)
        self.common_env = stack.common_env(self.desc, values)
        self.log_dir = Path(log_dir)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.procs = []
        self.capture = None

    def env(self, vendor):
        return ctl.env_for(self.bus, vendor, self.config)

    def build(self, restart_plant):
        """The supervised processes: the host's in order, then those on the bus as the provider
        places them (one supervised process may host several services)."""
        on_bus = []
        for s in self.specs:
            p = Process(s.name, s.argv, dict(self.env(s.vendor), **s.env), self.log_dir,
                        restart=restart_plant or not s.ends_run, placement=s.placement)
            p.beside = s.beside
            (on_bus if s.placement == "bus" else self.procs).append(p)
        placed = self.bus.place(on_bus)
        at = next((i for i, s in enumerate(self.specs) if s.placement == "bus"), len(self.specs))
        at = sum(1 for s in self.specs[:at] if s.placement != "bus")  # where the first one was
        self.procs[at:at] = placed
        return self.procs

    def service_names(self):
        """Every service of the run (what `pendantctl wait --ready` waits for), wherever it runs;
        not the helpers beside the stack (the recorder)."""
        return [n for s in self.specs if not s.beside for n in s.services]

    def operator_env(self):
        return dict(self.env(stack.vendor_of(self.desc, self.opts.dds, "controller")),
                    **self.common_env)


def record_stats(record):
    """The recorder's --stats file beside a recording FILE.mcap (None for a directory: a file per
    start, no single stats file)."""
    return record[:-len(".mcap")] + ".stats.json" if record and record.endswith(".mcap") else None


def run(opts, stop_flag=None):
    """The timed run: OUT/stack.json (restarts, events, ok), OUT/services.json (health snapshot),
    plant_sim's files and traces in OUT, logs in OUT/logs. Returns a RunResult."""
    stop_flag = {"stop": False} if stop_flag is None else stop_flag
    out = Path(opts.out).resolve()
    events = parse_events(opts)
    st = Stack(opts, out, out / "logs", plant_out=out)
    bus = st.bus
    log(f"{opts.platform} / {opts.controller} on {opts.dds}, bus {bus.describe()}")
    ok, done, session, helpers, procs, beside = True, [], None, [], [], []
    try:
        bus.setup(out)
        if opts.capture or bus.frames_elsewhere:  # before the processes: a provider may run it
            st.capture = bus.capture(out / "candump.log")  # beside the bus side
        procs = st.build(restart_plant=False)
        beside = [p for p in procs if p.beside]  # the recorder: first up, last down, not polled
        procs = [p for p in procs if not p.beside]
        for t_s, action in events:
            target = next((p for p in procs if p.name == action.partition("=")[2]), None)
            if action.split("=")[0] in SIGNALS and (target is None or not target.signals_reach):
                raise ValueError(f"--event {t_s}:{action}: no process here to signal "
                                 f"({bus.name} bus)")
        helpers = [start(st) for start in opts.beside]
        for p in beside:
            p.start(stop_flag)
        start_all(procs, bus, out, stop_flag, start_order(opts.start_order, procs, opts.start_seed),
                  opts.start_delay)
        env = st.operator_env()
        ctl.pendantctl(opts.bin, env, "wait", "--ready", ",".join(st.service_names()),
                       "--timeout", str(opts.ready_timeout), timeout=opts.ready_timeout + 10)
        log("all processes report active; arming")
        session = ctl.OperatorSession(opts.bin, env, out / "logs" / "pendantctl_session.log")
        session.command("arm")
        t0 = time.monotonic()
        for t_s, action in events:
            ok = supervise_until(procs, t0 + t_s, stop_flag)
            if not ok or stop_flag["stop"]:
                break
            done.append(run_event(opts, procs, session, t_s, action))
        ok = ok and supervise_until(procs, t0 + opts.duration, stop_flag)
        for p in beside:  # a run asked to record that did not is a failed run: the log is lost
            if not p.running():
                log(f"{p.name} ended during the run ({p.log_path})")
                ok = False
        # Written once every service and the active controller reported: a fresh participant
        # discovers Fast DDS ones slowly, secured only after a handshake with each.
        ctl.pendantctl(opts.bin, env, "snapshot", "--out", str(out / "services.json"), "--listen",
                       "20", "--until", ",".join(st.service_names()), timeout=40, check=False)
        bus.finish(out)
    except (RuntimeError, ValueError, subprocess.TimeoutExpired) as e:
        log(f"error: {e}")
        ok = False
    finally:
        if session is not None:
            session.close()
        stop_all(procs)
        stop_all(beside)  # after the services: it keeps their last samples
        for h in helpers:
            h.stop()
        if st.capture is not None:
            st.capture.stop()
        bus.collect(out)
        bus.teardown()
    (out / "stack.json").write_text(json.dumps({
        "restarts": {p.name: p.restarts for p in procs + beside}, "dds": opts.dds, "bus": bus.name,
        "can": bus.describe(), "ok": ok, "events": done, "thrusts_from": st.thrusts_from,
        "dds_per_process": {s.name: s.vendor for s in st.specs}}, indent=2))
    if not ok:
        log(f"run failed; logs in {out / 'logs'}")
    return RunResult(ok, bus, st.config)


def run_event(opts, procs, session, t_s, action):
    verb, _, arg = action.partition("=")
    record = {"t_s": t_s, "action": action, "monotonic_ns": time.monotonic_ns(),
              "realtime_ns": time.time_ns()}
    log(f"t = {t_s:.2f} s: {action}")
    if verb in ("arm", "disarm"):
        record["written_monotonic_ns"] = session.command(verb)
    elif verb == "controller":
        record["written_monotonic_ns"] = session.command(f"controller {arg}")
        record.update({"from": opts.controller, "to": arg})
    else:
        record["pid"] = next(p for p in procs if p.name == arg).signal(SIGNALS[verb])
    record["done_monotonic_ns"] = time.monotonic_ns()
    return record
