"""Bus providers: where the CAN bus is and how a run reaches it. One option selects one:

  none       no bus: esc_output and plant_sim run with `--can none`, plant_sim applies esc_output's
             MotorThrusts reports (DDS only, any kernel)
  vcan       vcan0 on this kernel (`modprobe vcan`; created when missing and root)
  can:IFACE  an existing SocketCAN interface, e.g. can:can0 or can:vcan1
  guest      a kernel without CAN: the processes placed on the bus (esc_output) run in a guest of
             their own that has vcan0, linked to the native rest (bus/guest/ says how)
  auto       vcan where the kernel has it, else guest where it can run (root and /dev/net/tun),
             else none

Every provider answers the same questions (Provider below), so the supervisor, the scenario runner,
the analysis and the tests never ask which one it is.
"""
import os
import shutil
import signal
import subprocess
import tempfile
from pathlib import Path

CHOICES = "auto|vcan|can:IFACE|guest|none"


class Provider:
    """A bus without processes of its own: the base every provider refines.

    name           what summary.json and status say (`none`, `vcan`, `can:can0`, `guest`)
    iface          the interface esc_output and plant_sim open (`none`: no bus)
    has_can        whether RawCommands reach a CAN bus (the latency end point)
    """
    name = "none"
    iface = "none"
    has_can = False
    timing_allowance_ms = 0  # scheduling allowance timing bounds add on this bus (printed beside)
    bus_side_first = False  # its bus side must be up before the native processes start
    frames_elsewhere = False  # plant_sim does not see the frames: a timed run captures them
    bus_side_here = True  # the processes placed on the bus run on this host (signals reach them)

    def plant_iface(self):
        """The interface plant_sim's simulated ESCs listen on (none: it takes the thrust reports)."""
        return self.iface

    def host_env(self):
        """DDS environment every native participant of a run needs (processes, pendantctl,
        recorders)."""
        return {}

    def setup(self, run_dir):
        """Called once before any process starts."""

    def wrap(self, proc):
        """Adjusts a process placed on the bus (stack.yaml `placement: bus`) before it starts."""
        return proc

    def start_bus_side(self, procs, stop_flag):
        """Starts the processes placed on the bus ahead of the rest (a provider whose bus side
        needs time to come up); returns the ones it started."""
        return []

    def capture(self, path):
        """Starts a `candump -L` of the bus into path (None without a bus); stop with .stop()."""
        if not self.has_can:
            return None
        return Candump(["candump", "-L", "-r", "8388608", self.iface], path)

    def started(self, out_dir):
        """Called once the processes placed on the bus are up."""

    def finish(self, out_dir):
        """Called after the run, before the processes stop. A bus side on another clock leaves
        OUT/bus_clock.json: {"frames_to_host_realtime_ns": add it to the candump log's kernel
        timestamps to get this host's CLOCK_REALTIME, "uncertainty_ns"} (frames_offset_ns)."""

    def collect(self, out_dir):
        """Called after every process stopped: leaves plant_sim's traces in out_dir on this host's
        clock (a bus side elsewhere brings its frames in). Returns what it found, or None."""
        return None

    def teardown(self):
        """Called last (also after a failure)."""

    def beside_bus(self, argv, env, seconds):
        """Popen of argv where the bus side runs (a reference measurement, e.g. ddsperf's pong)."""
        return subprocess.Popen(argv, env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)

    def describe(self):
        return {"none": "none (DDS only: plant_sim applies esc_output's thrust reports)"}.get(
            self.name, self.name)


class Candump:
    """candump -L into a spool file, moved into place at stop() (a write per frame is cheap there)."""

    def __init__(self, argv, path):
        self.path = Path(path)
        fd, self.spool = tempfile.mkstemp(prefix="candump.", dir=str(self.path.parent))
        os.close(fd)
        with open(self.spool, "wb") as f:
            self.popen = subprocess.Popen(argv, stdout=f, stderr=subprocess.DEVNULL,
                                          stdin=subprocess.DEVNULL, start_new_session=True)

    def stop(self):
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(10)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait()
        shutil.move(self.spool, self.path)


class SocketCan(Provider):
    """A SocketCAN interface of this kernel: vcan0 (created if missing) or a named one."""
    has_can = True

    def __init__(self, iface, create=False):
        self.iface, self.create = iface, create
        self.name = "vcan" if create else f"can:{iface}"

    def setup(self, run_dir):
        if link_flags(self.iface) is None:
            if not (self.create and vcan_available()):
                raise RuntimeError(f"--bus {self.name}: no interface {self.iface} on this kernel")
        subprocess.run(["ip", "link", "set", self.iface, "up"], stderr=subprocess.DEVNULL)


def link_flags(iface):
    """The interface's flags in this network namespace (`ip`, not /sys: sysfs may show another
    namespace's), or None when it does not exist."""
    r = subprocess.run(["ip", "-o", "link", "show", "dev", iface], capture_output=True, text=True)
    if r.returncode != 0 or "<" not in r.stdout:
        return None
    return r.stdout.split("<", 1)[1].split(">", 1)[0].split(",")


def vcan_available():
    """vcan0 exists, or this kernel can make it (CAN support and root)."""
    if link_flags("vcan0") is not None:
        return True
    ok = subprocess.run(["modprobe", "vcan"], stderr=subprocess.DEVNULL).returncode == 0
    return ok and subprocess.run(["ip", "link", "add", "dev", "vcan0", "type", "vcan"],
                                 stderr=subprocess.DEVNULL).returncode == 0


def resolve(spec, esc_vendor="cyclonedds", domain=None):
    """The provider for --bus SPEC. auto: vcan, else guest (only with esc_output on Cyclone DDS:
    Fast DDS in a one-CPU guest takes a few hundred commands a second, too few for the loop), else
    none. Raises ValueError naming the bad value."""
    from . import guest
    if spec == "auto":
        if vcan_available():
            return SocketCan("vcan0", create=True)
        if guest.available() and esc_vendor == "cyclonedds":
            return guest.GuestBus(domain)
        return Provider()
    if spec == "none":
        return Provider()
    if spec == "vcan":
        return SocketCan("vcan0", create=True)
    if spec.startswith("can:") and len(spec) > 4:
        return SocketCan(spec[4:])
    if spec == "guest":
        reason = guest.unavailable_reason()
        if reason:
            raise ValueError(f"--bus guest: {reason}")
        return guest.GuestBus(domain)
    raise ValueError(f"--bus: '{spec}': must be one of {CHOICES}")


def frames_offset_ns(run_dir):
    """(offset, uncertainty) ns from a run folder's bus_clock.json; (0, 0): the frames carry this
    host's clock."""
    import json
    try:
        j = json.loads((Path(run_dir) / "bus_clock.json").read_text())
    except (OSError, ValueError):
        return 0, 0
    return j["frames_to_host_realtime_ns"], j["uncertainty_ns"]
