"""pendantctl for the launcher: one-shot calls and the operator session of a timed run.

A stack started with `up` is reached directly: the supervisor runs on this host, and the bus
provider (recorded in status.json) gives the DDS environment a participant here needs.
"""
import os
import queue
import subprocess
import threading
from pathlib import Path

# How long pendantctl waits for the stack's answer: a fresh pendantctl discovers Fast DDS
# participants only after their next announcement, seconds later; 5 s (pendantctl's default) was
# seen to be too short in mixed runs.
ANSWER_TIMEOUT_S = 15.0


def env_for(bus, vendor, config=None, base=None):
    """The environment of a participant that joins a run: its vendor, the bus side's DDS settings."""
    env = dict(os.environ if base is None else base)
    env["PENDANT_DDS"] = vendor
    env.update(bus.host_env())
    if config:
        env["PENDANT_CONFIG"] = str(config)
    return env


def pendantctl(bin_dir, env, *words, timeout=30.0, check=True):
    r = subprocess.run([str(Path(bin_dir) / "pendantctl"), *words], env=env, timeout=timeout,
                       capture_output=True, text=True)
    if check and r.returncode != 0:
        raise RuntimeError(f"pendantctl {' '.join(words)} failed ({r.returncode}): "
                           f"{r.stderr.strip() or r.stdout.strip()}")
    return r


class OperatorSession:
    """One `pendantctl session` for the whole run: arm, disarm and controller switches go through
    a participant discovered long before, so an event's timing is the stack's, not a fresh
    participant's discovery (hundreds of ms to a guest)."""

    def __init__(self, bin_dir, env, log_path):
        self.log = open(log_path, "ab", buffering=0)
        self.popen = subprocess.Popen([str(Path(bin_dir) / "pendantctl"), "session", "--timeout",
                                       str(ANSWER_TIMEOUT_S)], env=env, stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, stderr=self.log, text=True, bufsize=1)
        self.lines = queue.Queue()
        threading.Thread(target=self._pump, daemon=True).start()
        self._expect(lambda line: line == "ready", "connect to the stack")

    def _pump(self):
        for line in self.popen.stdout:
            self.log.write(b"> " + line.encode())
            self.lines.put(line.strip())
        self.lines.put(None)

    def _expect(self, match, what):
        while True:
            try:
                line = self.lines.get(timeout=ANSWER_TIMEOUT_S + 5)
            except queue.Empty:
                raise RuntimeError(f"pendantctl session: no answer ({what})")
            if line is None:
                raise RuntimeError(f"pendantctl session ended ({what}); see its log")
            if match(line):
                return line

    def command(self, line):
        """Runs one command; returns the CLOCK_MONOTONIC ns of its write. Raises if refused."""
        self.popen.stdin.write(line + "\n")
        self.popen.stdin.flush()
        _, _verb, rc, written = self._expect(lambda t: t.startswith("done "), line).split()
        if rc != "0":
            raise RuntimeError(f"pendantctl session: '{line}' failed ({rc}); see its log")
        return int(written)

    def close(self):
        try:
            self.popen.stdin.close()
            self.popen.wait(10)
        except (OSError, subprocess.TimeoutExpired):
            self.popen.kill()
            self.popen.wait()
        self.log.close()
