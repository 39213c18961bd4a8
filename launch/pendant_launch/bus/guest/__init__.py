"""The guest bus (`--bus guest`): for a kernel without CAN. The processes placed on the bus
(esc_output, esc_nodes) run inside one user-mode-linux guest that has vcan0 (with-vcan, this
folder), linked to the native rest over a TAP device; everything about the guest lives here.

Link: one per DDS domain, N = PENDANT_DOMAIN % 250 + 1, device pendant-tapN, host 10.231.N.1, guest
10.231.N.2 (/24), so parallel runs on other domains do not meet. Every DDS participant binds its
side's address: Cyclone DDS through CYCLONEDDS_URI (Pendant's configuration, whose data is unicast,
plus the interface), Fast DDS through
PENDANT_FASTDDS_INTERFACE with UDP only (the guest shares no memory with the host).

Order: the guest boots first and the native participants start once the TAP device has carrier
(Fast DDS drops an interface without carrier from its whitelist for good).

Clocks: the guest's CLOCK_MONOTONIC starts at its boot. After every boot clock_probe.py (served in
the guest, queried over the link: shortest of 50 UDP round trips) measures it against the host's
and hands the offset to esc_output (`--source-clock-offset-ns`, through a file the guest's script
waits for), so esc_output's source-age check compares like with like. The probes before and after
the run (guest_clock_start.json, guest_clock_end.json in the run folder) move candump's frames and
esc_output's report times onto the host's clocks afterwards (collect()).
"""
import json
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path

from .. import Provider, link_flags

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[3]
WITH_VCAN = HERE / "with-vcan"
CLOCK_PROBE = HERE / "clock_probe.py"
PYTHON = "/usr/bin/python3" if Path("/usr/bin/python3").exists() else sys.executable
UML_KERNEL = os.environ.get("PENDANT_UML_KERNEL", "/usr/bin/linux.uml")
ESC_OUTPUT_NODE = 10
ALLOWANCE_MS = float(os.environ.get("PENDANT_GUEST_ALLOWANCE_MS", "40"))


def unavailable_reason():
    if os.geteuid() != 0:
        return "needs root (the guest's TAP link)"
    if not Path("/dev/net/tun").exists():
        return "needs /dev/net/tun (the guest's TAP link)"
    if not Path(UML_KERNEL).exists():
        return f"needs {UML_KERNEL} (Debian's user-mode-linux)"
    return None


def available():
    return unavailable_reason() is None


def log(msg):
    print(f"[bus guest] {msg}", file=sys.stderr, flush=True)


def probe(address, path=None, quiet=False):
    """The guest's clocks against the host's (clock_probe.py query); returns them."""
    argv = [PYTHON, str(CLOCK_PROBE), "query", "--host", address]
    if path:
        argv += ["--out", str(path)]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=60)
    if r.returncode != 0:
        raise RuntimeError(f"guest clock probe failed: {r.stderr.strip()}")
    j = json.loads(r.stdout)
    if not quiet:
        log(f"guest clock: realtime {j['guest_minus_host_ns'] / 1e3:+.0f} us from the host's "
            f"(+-{j['uncertainty_ns'] / 1e3:.0f} us)")
    return j


class GuestBus(Provider):
    name = "guest"
    iface = "vcan0"
    has_can = True
    bus_side_first = True
    # The guest is one emulated CPU on a shared host, at times not run for tens of ms: timing
    # bounds add this on the guest bus (and inside with-vcan's guest, which exports the same).
    timing_allowance_ms = ALLOWANCE_MS
    frames_elsewhere = True
    bus_side_here = False

    def __init__(self, domain=None):
        if domain is None:
            domain = int(os.environ.get("PENDANT_DOMAIN", "0") or 0)
        self.index = int(domain) % 250 + 1
        self.device = f"pendant-tap{self.index}"
        self.host_ip, self.guest_ip = f"10.231.{self.index}.1", f"10.231.{self.index}.2"
        self.created = False
        self.candump_path = None
        self.guests = []

    # ------------------------------------------------------------------ link
    def dds_env(self, address):
        uri = (f"file://{ROOT / 'deploy' / 'dds' / 'cyclonedds.xml'},<General><Interfaces>"
               f"<NetworkInterface address=\"{address}\"/></Interfaces></General>")
        return {"CYCLONEDDS_URI": uri, "PENDANT_FASTDDS_INTERFACE": address,
                "PENDANT_FASTDDS_TRANSPORT": "udp"}

    def host_env(self):
        return self.dds_env(self.host_ip)

    def plant_iface(self):
        return "none"  # plant_sim stays native: the ESC nodes run beside esc_output (esc_nodes)

    def setup(self, run_dir):
        if link_flags(self.device) is not None:
            return
        dev = self.device
        for argv in (["ip", "tuntap", "add", "dev", dev, "mode", "tap"],
                     ["ip", "addr", "add", f"{self.host_ip}/24", "dev", dev],
                     ["ip", "link", "set", dev, "up", "multicast", "on"]):
            r = subprocess.run(argv, capture_output=True, text=True)
            if r.returncode != 0:
                self.teardown()
                raise RuntimeError(f"cannot set up {dev}: {' '.join(argv)}: {r.stderr.strip()}")
            self.created = True

    def teardown(self):
        if self.created:
            subprocess.run(["ip", "link", "del", self.device], stderr=subprocess.DEVNULL)
            self.created = False

    def carrier(self):
        return "LOWER_UP" in (link_flags(self.device) or [])

    def guest_argv(self, argv, seconds):
        return [str(WITH_VCAN), "--tap", self.device, "--guest-ip", self.guest_ip, "--timeout",
                str(int(seconds)), "--"] + list(argv)

    # ------------------------------------------------------------------ processes
    def capture(self, path):
        self.candump_path = Path(path).resolve()  # candump runs beside esc_output in the guest

        class InGuest:
            def stop(self):
                pass  # the guest's script moves the capture into place when it stops
        return InGuest()

    def place(self, procs):
        """All processes placed on the bus share one guest (one link, one vcan0): the first
        (esc_output, stack.yaml's order) is the supervised one, the others run beside it there."""
        return [self.wrap(procs[0], riders=procs[1:])] if procs else []

    def rider_lines(self, riders, base_env):
        """Each rider (e.g. esc_nodes) started in the guest with its own log and the environment it
        differs in from the supervised process (its DDS vendor), and how to stop it."""
        q = shlex.quote
        start, stop = [], []
        for i, r in enumerate(riders):
            env = [f"{k}={v}" for k, v in sorted(r.env.items()) if base_env.get(k) != v]
            argv = (["env"] + env if env else []) + list(r.argv)
            start.append(f"echo --- start $(date +%H:%M:%S) in the guest: {q(' '.join(r.argv))}"
                         f" >> {q(str(r.log_path))}")
            start.append(" ".join(q(a) for a in argv)
                         + f" >> {q(str(r.log_path))} 2>&1 & rider{i}=$!")
            stop.append(f"kill -TERM $rider{i} 2>/dev/null; wait $rider{i}")
        return start, stop

    def wrap(self, proc, riders=()):
        """The process runs in the guest: with candump (when a capture was asked), the clock
        probe's server and the riders beside it; it starts once the host has left the clock offset
        of this boot. The riders stop after it."""
        q = shlex.quote
        offset_file = Path(proc.log_path).with_suffix(".clock_offset_ns")
        rider_start, rider_stop = self.rider_lines(riders, proc.env)
        script = ["set -u", f"{q(PYTHON)} {q(str(CLOCK_PROBE))} serve & probe=$!"]
        if self.candump_path:  # spooled in the guest's tmpfs: a hostfs write per frame is costly
            script.append("candump -L -r 8388608 vcan0 > /tmp/candump.log & dump=$!")
        script += rider_start
        script += [f"for i in $(seq 600); do [ -s {q(str(offset_file))} ] && break; sleep 0.1; done",
                   f"[ -s {q(str(offset_file))} ] || {{ echo 'no clock offset' >&2; exit 3; }}",
                   " ".join(q(a) for a in proc.argv)
                   + f' --source-clock-offset-ns "$(cat {q(str(offset_file))})" & child=$!',
                   "trap 'kill -TERM $child' TERM INT",
                   "rc=0; while kill -0 $child 2>/dev/null; do wait $child; rc=$?; done",
                   *rider_stop, "kill $probe 2>/dev/null"]
        if self.candump_path:
            script += ["kill -INT $dump; wait $dump",
                       f"mv /tmp/candump.log {q(str(self.candump_path))}"]
        script.append("exit $rc")
        proc.argv = self.guest_argv(["bash", "-c", "\n".join(script)], 30 * 86400)
        proc.env = dict(proc.env, **self.dds_env(self.guest_ip))
        proc.stop_timeout = 25.0

        def boot(p, stop_flag):
            offset_file.unlink(missing_ok=True)  # the last boot's offset is not this one's
            t0 = time.monotonic()
            while not self.carrier():
                if p.popen.poll() is not None or stop_flag.get("stop") or time.monotonic() - t0 > 90:
                    raise RuntimeError(f"the guest did not bring {self.device} up ({p.log_path})")
                time.sleep(0.1)
            log(f"{self.device} has carrier after {time.monotonic() - t0:.1f} s (guest up)")
            while True:
                try:
                    j = probe(self.guest_ip, quiet=True)
                    break
                except RuntimeError:  # the probe server starts a moment after the link
                    if stop_flag.get("stop") or time.monotonic() - t0 > 60:
                        raise
            tmp = offset_file.with_suffix(".tmp")
            tmp.write_text(f"{j['guest_mono_minus_host_mono_ns']}\n")
            tmp.replace(offset_file)  # atomic: the guest never reads half a number
            log(f"guest CLOCK_MONOTONIC {j['guest_mono_minus_host_mono_ns'] / 1e9:+.6f} s from "
                f"the host's (+-{j['uncertainty_ns'] / 1e3:.0f} us): {p.name}'s source clock offset")
        proc.after_start = boot
        proc.signals_reach = False  # host signals do not reach a process in the guest
        return proc

    def started(self, out_dir):
        probe(self.guest_ip, Path(out_dir) / "guest_clock_start.json")

    def finish(self, out_dir):
        from . import clock_probe
        try:
            probe(self.guest_ip, Path(out_dir) / "guest_clock_end.json")
        except (RuntimeError, subprocess.TimeoutExpired) as e:
            log(f"end clock probe: {e}")
        clocks = clock_probe.load(str(out_dir))
        if clocks:  # the frames carry the guest kernel's CLOCK_REALTIME
            (Path(out_dir) / "bus_clock.json").write_text(json.dumps({
                "frames_to_host_realtime_ns": -clocks["guest_minus_host_ns"],
                "uncertainty_ns": clocks["realtime_uncertainty_ns"]}))

    def beside_bus(self, argv, env, seconds):
        return subprocess.Popen(self.guest_argv(argv, seconds + 60),
                                env=dict(env, **self.dds_env(self.guest_ip)),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def describe(self):
        return (f"guest (esc_output, the processes beside it and vcan0 in user-mode-linux over "
                f"{self.device}, the rest native)")

    # ------------------------------------------------------------------ after the run
    def collect(self, out_dir):
        """Writes plant_sim's trace_can.csv from the guest's candump and moves esc_output's report
        times (trace_thrusts.csv, the guest's CLOCK_MONOTONIC) onto the host's CLOCK_MONOTONIC, so
        the analysis reads one host's clock as for every other bus. Returns what it found."""
        from . import clock_probe
        sys.path.insert(0, str(ROOT / "tools" / "canlog"))
        import canlog
        d = Path(out_dir)
        info_path = d / "trace_info.json"
        clocks = clock_probe.load(str(d))
        if clocks is None or not (d / "candump.log").exists() or not info_path.exists():
            return None
        info = json.loads(info_path.read_text())
        if info.get("bus_collected"):
            return info["bus"]
        mono, rt_minus_mono = clocks["guest_mono_minus_host_mono_ns"], \
            clocks["guest_realtime_minus_monotonic_ns"]
        transfers, errors = canlog.raw_commands(d / "candump.log", node=ESC_OUTPUT_NODE)

        def host_mono(guest_rt_ns):
            return guest_rt_ns - rt_minus_mono - mono
        with open(d / "trace_can.csv", "w") as f:
            f.write("transfer_id,first_rx_ns,last_rx_ns,nonzero\n")
            for t in transfers:
                f.write(f"{t.tid},{host_mono(t.t_first_ns)},{host_mono(t.t_ns)},"
                        f"{0 if t.zero else 1}\n")
        path = d / "trace_thrusts.csv"
        header, *lines = path.read_text().splitlines()
        with open(path, "w") as f:  # only the report's own publish time is the guest's clock
            f.write(header + "\n")
            for row in (list(map(int, line.split(","))) for line in lines if line):
                row[3] -= mono
                f.write(",".join(map(str, row)) + "\n")
        found = {"raw_commands": len(transfers), "capture_errors": errors,
                 "guest_mono_minus_host_mono_ns": mono,
                 "clock_uncertainty_us": clocks["monotonic_uncertainty_ns"] / 1e3}
        info.update({"can": True, "bus_collected": True, "bus": found})
        info_path.write_text(json.dumps(info, indent=2))
        return found
