"""Supervised processes, as systemd runs the units on a companion computer: every process' output
goes to LOG_DIR/<name>.log; one that exits with a failure is restarted after a 0.5 s back-off
(Restart=on-failure); a clean exit or a stop by the supervisor is final. SIGTERM stops a process
(SIGKILL after its stop timeout).

`up` runs `python3 -m pendant_launch supervise` in the background; it writes RUN_DIR/status.json
every 100 ms (read by `status`, `down`, `ctl` and the tests) until SIGTERM.
"""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

RESTART_BACKOFF_S = 0.5
_T0 = time.monotonic()


def log(msg):
    print(f"[pendant {time.monotonic() - _T0:6.1f} s] {msg}", file=sys.stderr, flush=True)


def describe(code):
    return f"signal {-code}" if code < 0 else f"status {code}"


class Process:
    """One supervised child. after_start(process, stop_flag), when set (a bus provider's), runs
    after every start and raises RuntimeError when the process did not come up."""

    def __init__(self, name, argv, env, log_dir, restart=True, stop_timeout=5.0, placement="host"):
        self.name, self.argv, self.env, self.restart = name, list(argv), dict(env), restart
        self.stop_timeout, self.placement = stop_timeout, placement
        self.log_path = Path(log_dir) / f"{name}.log"
        self.popen = None
        self.restarts = 0
        self.stopping = False
        self.next_start = 0.0
        self.started_ns = None  # CLOCK_REALTIME of the latest start
        self.after_start = None
        self.signals_reach = True  # False: host signals do not reach it (it runs elsewhere)
        self.beside = False  # a helper beside the stack (the recorder): not in the ready wait

    def start(self, stop_flag=None):
        self.started_ns = time.time_ns()
        with open(self.log_path, "ab", buffering=0) as logf:
            logf.write(f"--- start {time.strftime('%H:%M:%S')}: {' '.join(self.argv)}\n".encode())
            self.popen = subprocess.Popen(self.argv, env=self.env, stdout=logf,
                                          stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                          start_new_session=True)
        if self.after_start:
            self.after_start(self, stop_flag if stop_flag is not None else {})

    def running(self):
        return self.popen is not None and self.popen.poll() is None

    def poll(self, stop_flag=None):
        """Restarts the process when it failed (after the back-off). Returns its exit code once it
        ended for good, else None."""
        if self.popen is None:
            if time.monotonic() >= self.next_start:
                try:
                    self.start(stop_flag)
                except RuntimeError as e:
                    log(f"{self.name}: {e}; retrying")
                    self.stop()
                    self.stopping, self.popen = False, None
                    self.restarts += 1
                    self.next_start = time.monotonic() + RESTART_BACKOFF_S
            return None
        code = self.popen.poll()
        if code is None or self.stopping:
            return code
        if code != 0 and self.restart:
            self.restarts += 1
            log(f"{self.name} exited with {describe(code)}; restarting ({self.restarts})")
            self.popen = None
            self.next_start = time.monotonic() + RESTART_BACKOFF_S
            return None
        return code

    def signal(self, sig):
        if not self.signals_reach or not self.running():
            raise RuntimeError(f"{self.name}: not running here, out of reach of signals")
        self.popen.send_signal(sig)
        return self.popen.pid

    def stop(self, timeout=None):
        timeout = self.stop_timeout if timeout is None else timeout
        self.stopping = True
        if not self.running():
            return
        self.popen.send_signal(signal.SIGTERM)
        self.popen.send_signal(signal.SIGCONT)  # a stopped process must run to exit
        try:
            self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            log(f"{self.name} did not stop within {timeout} s; killing it")
            self.popen.kill()
            self.popen.wait()


def stop_flag_on_signals():
    """{'stop': False}, set True by SIGTERM or SIGINT."""
    flag = {"stop": False}
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: flag.__setitem__("stop", True))
    return flag


def start_all(procs, bus, out_dir, stop_flag, order=None, delay_s=0.0):
    """Starts the processes (order: a list of them; default as given). The bus side first when the
    provider needs it up before the rest; then bus.started(out_dir)."""
    order = list(order or procs)
    first = [p for p in order if p.placement == "bus"] if bus.bus_side_first else []
    for p in first:
        p.start(stop_flag)
        order.remove(p)
    if first:
        bus.started(out_dir)
    log(f"start order: {', '.join(p.name for p in order)}"
        + (f", {delay_s:.2f} s apart" if delay_s > 0 else ""))
    for i, p in enumerate(order):
        if i > 0 and delay_s > 0 and not supervise_until(order[:i], time.monotonic() + delay_s,
                                                         stop_flag):
            raise RuntimeError("a process ended during the staggered start")
        p.start(stop_flag)
    if not first:
        bus.started(out_dir)


def supervise_until(procs, deadline, stop_flag):
    """Polls (restarts) until the deadline or a stop. False when a process without restart ended."""
    while time.monotonic() < deadline and not stop_flag["stop"]:
        for p in procs:
            code = p.poll(stop_flag)
            if code is not None and not p.stopping and not p.restart:
                log(f"{p.name} ended with {describe(code)}")
                return False
        time.sleep(0.05)
    return True


def stop_all(procs):
    for p in reversed(procs):
        p.stop()


def status_of(procs, extra):
    return dict(extra, updated=time.time(), processes={
        p.name: {"pid": p.popen.pid if p.popen else None, "running": p.running(),
                 "restarts": p.restarts, "started_ns": p.started_ns, "log": str(p.log_path)}
        for p in procs})


def serve(procs, bus, run_dir, stop_flag, extra):
    """The `up` supervisor's loop: restarts, status.json every 100 ms, until a stop."""
    run_dir = Path(run_dir)
    while not stop_flag["stop"]:
        for p in procs:
            p.poll(stop_flag)
        tmp = run_dir / "status.json.tmp"
        tmp.write_text(json.dumps(status_of(procs, extra), indent=2))
        tmp.replace(run_dir / "status.json")
        time.sleep(0.1)


def read_status(run_dir):
    """The supervisor's status, or None when missing or stale (the supervisor is gone)."""
    try:
        status = json.loads((Path(run_dir) / "status.json").read_text())
    except (OSError, ValueError):
        return None
    return status if time.time() - status.get("updated", 0) < 3.0 else None


def down(run_dir, timeout_s=60.0):
    """Stops the `up` supervisor of run_dir (its pid is in supervisor.pid) and waits for it."""
    run_dir = Path(run_dir)
    pid_path = run_dir / "supervisor.pid"
    if not pid_path.exists():
        return False
    pid = int(pid_path.read_text())
    try:
        os.kill(pid, signal.SIGTERM)
    except ProcessLookupError:
        pid_path.unlink(missing_ok=True)
        return False
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            os.waitpid(pid, os.WNOHANG)  # reaped if it is our own child (up in this process)
        except ChildProcessError:
            pass
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        os.kill(pid, signal.SIGKILL)
    pid_path.unlink(missing_ok=True)
    (run_dir / "status.json").unlink(missing_ok=True)
    return True
