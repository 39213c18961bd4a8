"""The launcher's command line (`./deploy/pendant sim|up|down|status|ctl|latency` call it):

  sim      the main job: a timed run from the paper's initial condition, then the analysis
           (summary.json, timeseries.csv, latency.csv, plots, logs/ in --out) and the report
  up       the stack in the background under the supervisor; down, status; ctl ARGS: pendantctl
  latency  end-to-end and per-hop latency (pendant_launch/latency.py)

Common: --platform od|pt|ma --controller lqr|pdplus --dds cyclonedds|fastdds|mixed
--bus auto|vcan|can:IFACE|guest|none --vehicle (no simulation overlay) --bin DIR, and one flag per
run option of launch/stack.yaml (--standby, --no-plant, --initial ...).
"""
import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from . import analysis, bus as buses, ctl, security, stack, supervisor
from .scenario import RunOptions, Stack, run, other_law
from .supervisor import log, read_status

ROOT = Path(__file__).resolve().parents[2]
PYTHON = "/usr/bin/python3" if Path("/usr/bin/python3").exists() else sys.executable
DEFAULT_RUN_DIR = os.environ.get("PENDANT_RUN_DIR", str(ROOT / "out" / "stack"))


def add_common(p, desc):
    d = RunOptions(out="")
    p.add_argument("--platform", default="pt", choices=["od", "pt", "ma"])
    p.add_argument("--controller", default="lqr", choices=["lqr", "pdplus"])
    p.add_argument("--dds", default=d.dds, choices=stack.dds_choices(desc))
    p.add_argument("--bus", default="auto", metavar=buses.CHOICES,
                   help="where the CAN bus is (bus/__init__.py; default auto)")
    p.add_argument("--bin", default=d.bin)
    p.add_argument("--config", default=d.base_config, help="the vehicle configuration")
    p.add_argument("--vehicle", action="store_true",
                   help="run the vehicle configuration without the simulation overlay")
    p.add_argument("--capture", action="store_true", help="candump -L the bus into OUT/candump.log")
    stack.add_options(p, desc)


def add_timed(p):
    p.add_argument("--duration", type=float, default=20.0, help="s after arming (20)")
    p.add_argument("--event", action="append", default=[], metavar="T:ACTION",
                   help="at T s after arming (repeatable): arm | disarm | controller=NAME | "
                        "stop=PROC | cont=PROC | kill=PROC")
    p.add_argument("--start-order", default=None, help="names comma-separated, reverse or random")
    p.add_argument("--start-delay", type=float, default=0.0, help="s between two starts")
    p.add_argument("--start-seed", type=int, default=None)
    p.add_argument("--ready-timeout", type=float, default=30.0)


def options(args, desc, out, **extra):
    return RunOptions(out=str(out), bin=str(Path(args.bin).resolve()), platform=args.platform,
                      controller=args.controller, dds=args.dds, bus=args.bus,
                      capture=args.capture, vehicle=args.vehicle, base_config=args.config,
                      options=stack.option_values(args, desc), **extra)


def timed(args, desc, out, **extra):
    return options(args, desc, out, duration=args.duration, events=list(args.event),
                   start_order=args.start_order, start_delay=args.start_delay,
                   start_seed=args.start_seed, ready_timeout=args.ready_timeout, **extra)


def check_out(path):
    """Run folders stay off /tmp: a guest mounts a private one."""
    path = Path(path).resolve()
    if path.is_relative_to("/tmp"):
        raise SystemExit(f"pendant: {path}: must not be under /tmp (a guest has a private /tmp)")
    path.mkdir(parents=True, exist_ok=True)
    return path


def cmd_sim(args, desc):
    out = check_out(args.out)
    if not args.opt_record:  # on by default: the whole run into OUT/run.mcap (--no-record)
        args.opt_record = str(out / "run.mcap")
    opts = timed(args, desc, out, swap_at=args.swap_at, swap_to=other_law(args.controller))
    swap = f", swap to {opts.swap_to} at {opts.swap_at:g} s" if 0 < opts.swap_at < opts.duration \
        else ""
    print(f"[sim] {opts.platform} / {opts.controller} on {opts.dds}, {opts.duration:g} s{swap}",
          flush=True)
    ok = run(opts, supervisor.stop_flag_on_signals()).ok
    summary = analysis.summarize(out)
    if summary is None:
        print(f"[report] no complete run in {out}", file=sys.stderr)
        return 1
    analysis.report(out, summary)
    return 0 if ok else 1


def cmd_up(args, desc):
    d = check_out(args.run_dir)
    if read_status(d) is not None:
        log(f"already up (run dir {d}); `pendant down` first")
        return 1
    log_dir = check_out(args.log_dir or d / "logs")
    if not args.opt_record:  # on by default: RUN_DIR/recordings/, one file per recorder start
        args.opt_record = f"{d / 'recordings'}/"
    else:  # the supervisor runs from the repository's root
        args.opt_record = str(Path(args.opt_record).resolve()) + \
            ("/" if args.opt_record.endswith("/") else "")
    opts = options(args, desc, d)
    security.prepare(opts, log)  # refused before the supervisor starts (--dds mixed)
    stack.check_composed(desc, dict(opts.options, dds=opts.dds))  # --composed --dds mixed too
    opts.bus = buses.resolve(stack.bus_of(desc, opts.options, opts.bus),
                             stack.vendor_of(desc, opts.dds, "esc_output")).name
    spec = {"options": dataclasses.asdict(opts), "log_dir": str(log_dir),
            "plant_out": str(Path(args.plant_out).resolve()) if args.plant_out else None}
    (d / "up.json").write_text(json.dumps(spec, indent=2))
    env = dict(os.environ, PYTHONPATH=str(ROOT / "launch"))
    with open(log_dir / "supervisor.log", "ab", buffering=0) as f:
        proc = subprocess.Popen([PYTHON, "-m", "pendant_launch", "supervise", "--run-dir", str(d)],
                                stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True, cwd=str(ROOT), env=env)
    (d / "supervisor.pid").write_text(str(proc.pid))
    for _ in range(1200):
        status = read_status(d)
        if status is not None:
            log(f"up (bus {status['can']}): logs in {log_dir}; `pendant status` / `pendant down`")
            return 0
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    log(f"the supervisor did not come up; see {log_dir / 'supervisor.log'}")
    supervisor.down(d)
    return 1


def cmd_supervise(args, desc):
    d = Path(args.run_dir)
    spec = json.loads((d / "up.json").read_text())
    opts = RunOptions(**spec["options"])
    flag = supervisor.stop_flag_on_signals()
    st = Stack(opts, d, spec["log_dir"], plant_out=spec["plant_out"])
    bus, procs = st.bus, []
    extra = {"bus": bus.name, "can": bus.describe(), "dds": opts.dds, "bin": opts.bin,
             "domain": os.environ.get("PENDANT_DOMAIN", "0"),
             "operator_vendor": stack.vendor_of(st.desc, opts.dds, "controller"),
             "config": str(st.config), "secure": opts.options.get("secure")}
    try:
        bus.setup(d)
        if opts.capture:  # before the processes: a provider may run it beside the bus side
            st.capture = bus.capture(d / "candump.log")
        procs = st.build(restart_plant=True)  # every unit Restart=on-failure
        supervisor.start_all(procs, bus, d, flag)
        supervisor.serve(procs, bus, d, flag, extra)
        bus.finish(d)
    except RuntimeError as e:
        log(f"error: {e}")
        return 1
    finally:
        supervisor.stop_all(procs)
        if st.capture is not None:
            st.capture.stop()
        bus.teardown()
        (d / "status.json").unlink(missing_ok=True)
    return 0


def cmd_down(args, desc):
    log("down" if supervisor.down(args.run_dir) else "not up")
    return 0


def cmd_status(args, desc):
    status = read_status(args.run_dir)
    if status is None:
        print("pendant stack: down")
        return 3
    print(f"pendant stack: up (bus {status['can']}, dds {status['dds']}), run dir {args.run_dir}")
    for name, s in status["processes"].items():
        state = "running" if s["running"] else "restarting"
        print(f"  {name:<18} {state:<10} restarts {s['restarts']:<3} {s['log']}")
    return 0


def ctl_env(run_dir):
    """(bin dir, environment) of a pendantctl that joins the stack `up` in run_dir (None: down)."""
    status = read_status(run_dir)
    if status is None:
        return None, None
    bus = buses.resolve(status["bus"], domain=int(status["domain"]))
    env = ctl.env_for(bus, status["operator_vendor"], status.get("config"))
    if status.get("secure"):  # pendantctl presents the operator identity of this folder
        env[security.ENV] = status["secure"]
    return status["bin"], env


def cmd_ctl(args, desc):
    bin_dir, env = ctl_env(args.run_dir)
    if env is None:
        log("not up (`pendant up` first)")
        return 4
    words = args.words[1:] if args.words[:1] == ["--"] else args.words
    return subprocess.run([str(Path(bin_dir) / "pendantctl"), *words], env=env).returncode


def parser(desc):
    ap = argparse.ArgumentParser(prog="pendant", description=__doc__.splitlines()[0],
                                 epilog="\n".join(__doc__.splitlines()[1:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("sim", help="the main job")
    add_common(p, desc)
    add_timed(p)
    p.add_argument("--swap-at", type=float, default=10.0,
                   help="swap to the other law at this s after arming (0: no swap)")
    p.add_argument("--out", default=str(ROOT / "out" / "sim"))
    p = sub.add_parser("up", help="start the stack in the background")
    add_common(p, desc)
    p.add_argument("--run-dir", default=DEFAULT_RUN_DIR)
    p.add_argument("--log-dir", default=None)
    p.add_argument("--plant-out", default=None, help="plant_sim writes its files here at exit")
    for name in ("down", "status", "supervise", "ctl"):
        p = sub.add_parser(name)
        p.add_argument("--run-dir", default=DEFAULT_RUN_DIR)
        if name == "ctl":
            p.add_argument("words", nargs=argparse.REMAINDER, help="pendantctl arguments")
    from . import latency
    latency.add_parser(sub, desc)
    return ap


def main(argv=None):
    desc = stack.load()
    args = parser(desc).parse_args(argv)
    from . import latency
    commands = {"sim": cmd_sim, "up": cmd_up, "supervise": cmd_supervise, "down": cmd_down,
                "status": cmd_status, "ctl": cmd_ctl, "latency": latency.cmd_latency}
    try:
        return commands[args.command](args, desc)
    except ValueError as e:
        print(f"pendant: {e}", file=sys.stderr)
        return 2
