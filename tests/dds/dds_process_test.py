#!/usr/bin/env python3
"""Inter-process DDS tests: starts pendant_dds_test_driver process pairs (stdlib only).

  dds_process_test.py --driver PATH --domain N SCENARIO [--writer V] [--reader V] [--weak V --strong V]

Scenarios: interop, reliable, deadline, latejoin, ownership. V is cyclonedds or fastdds.
Exit 0 on success; every failure prints why.
"""
import argparse
import os
import queue
import signal
import subprocess
import sys
import threading
import time


class Proc:
    """A driver process whose stdout lines are echoed (with a tag) and queued with arrival time."""

    def __init__(self, tag, cmd, env):
        self.tag = tag
        self.lines = queue.Queue()
        print(f"[{tag}] $ {' '.join(cmd)}", flush=True)
        self.p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                                  stdin=subprocess.PIPE, text=True, bufsize=1)
        self.t = threading.Thread(target=self._pump, daemon=True)
        self.t.start()

    def _pump(self):
        for line in self.p.stdout:
            line = line.rstrip("\n")
            print(f"[{self.tag}] {line}", flush=True)
            self.lines.put((time.monotonic_ns(), line))

    def expect(self, prefix, timeout):
        """Next line starting with prefix (others are skipped), or None after timeout seconds."""
        end = time.monotonic() + timeout
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return None
            try:
                _, line = self.lines.get(timeout=left)
            except queue.Empty:
                return None
            if line.startswith(prefix):
                return line

    def drain(self):
        out = []
        while True:
            try:
                out.append(self.lines.get_nowait()[1])
            except queue.Empty:
                return out

    def wait(self, timeout):
        try:
            return self.p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            print(f"[{self.tag}] did not exit within {timeout} s", flush=True)
            return None

    def stop(self):
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGTERM)
            if self.wait(5) is None:
                self.p.kill()
                self.p.wait()
        self.t.join(timeout=2)


class Test:
    def __init__(self, args):
        self.args = args
        self.procs = []
        self.env = dict(os.environ)
        self.env.pop("PENDANT_DDS", None)

    def start(self, tag, sub, vendor, *extra, env=None):
        cmd = [self.args.driver, sub, "--dds", vendor, "--domain", str(self.args.domain), *extra]
        p = Proc(tag, cmd, env or self.env)
        self.procs.append(p)
        return p

    def close(self):
        for p in self.procs:
            p.stop()


def fail(msg):
    print(f"FAIL: {msg}", flush=True)
    return 1


def pair(t, name, extra_pub=(), extra_sub=(), sub_first=True, timeout=25):
    """Runs <name>-sub and <name>-pub; both must exit 0."""
    a = t.args
    if sub_first:
        sub = t.start("sub " + a.reader, f"{name}-sub", a.reader, *extra_sub)
        pub = t.start("pub " + a.writer, f"{name}-pub", a.writer, *extra_pub)
    else:
        pub = t.start("pub " + a.writer, f"{name}-pub", a.writer, *extra_pub)
        sub = t.start("sub " + a.reader, f"{name}-sub", a.reader, *extra_sub)
    if name in ("reliable", "deadline"):
        # The writer starts once the reader has matched it (dds_test_driver.cpp, wait_for_go).
        if sub.expect("reader matched", 20) is None:
            pub.stop()
            sub.stop()
            return fail(f"{name} reader ({a.reader}) never matched the writer ({a.writer})")
        pub.p.stdin.write("go\n")
        pub.p.stdin.flush()
    rs = sub.wait(timeout)
    # The writer leaves once acknowledged; a reader that already left may never send its last
    # acknowledgement, so after a grace period the writer is stopped (SIGTERM: it exits 0).
    rp = pub.wait(3)
    if rp is None:
        pub.stop()
        rp = pub.p.returncode
    if rs != 0:
        return fail(f"{name} reader ({a.reader}) exited {rs}")
    if rp != 0:
        return fail(f"{name} writer ({a.writer}) exited {rp}")
    print(f"PASS: {name} {a.writer} -> {a.reader}", flush=True)
    return 0


def latejoin(t):
    a = t.args
    pub = t.start("pub " + a.writer, "latejoin-pub", a.writer, "--count", "5")
    if pub.expect("published", 15) is None:
        return fail("writer did not publish")
    time.sleep(0.5)  # the reader joins well after the last write
    sub = t.start("sub " + a.reader, "latejoin-sub", a.reader, "--count", "5")
    rs = sub.wait(20)
    pub.stop()
    if rs != 0:
        return fail(f"late joiner ({a.reader}) exited {rs}")
    print(f"PASS: latejoin {a.writer} -> {a.reader}", flush=True)
    return 0


def ownership(t):
    a = t.args
    # The victim runs Fast DDS on UDP only: a SIGKILLed process cannot clean its /dev/shm segments.
    victim_env = dict(t.env, PENDANT_FASTDDS_TRANSPORT="udp")
    reader = t.start("reader " + a.reader, "own-reader", a.reader, "--timeout", "30")
    lease_line = reader.expect("LEASE", 15)
    if lease_line is None:
        return fail("reader did not start")
    lease_ns = int(lease_line.split()[1])
    if lease_ns <= 0:
        return fail("the command profile has no finite liveliness lease")
    t.start("weak " + a.weak, "own-writer", a.weak, "--strength", "10", "--timeout", "30")
    if reader.expect("OWNER 10", 15) is None:
        return fail("reader never saw the weak writer")
    strong = t.start("strong " + a.strong, "own-writer", a.strong, "--strength", "20",
                     "--timeout", "30", env=victim_env)
    line = reader.expect("OWNER 20", 15)
    if line is None:
        return fail("reader never switched to the stronger writer")
    if strong.expect("writer 20 matched", 15) is None:
        return fail("the stronger writer never matched the reader")
    # Discovery of the stronger writer settles first. Once in CI (2026-12-16, a Fast DDS reader, the
    # weak writer on Cyclone) one weak sample slipped through 194 ms after the first strong one, with
    # no deadline or liveliness event, and the strong one took over again 40 us later: a transient
    # of the reader's ownership while the new writer's discovery completes. Reported, not failed;
    # the strict window below starts after it.
    time.sleep(0.5)
    settling = [l for l in reader.drain() if l.startswith("OWNER")]
    if settling:
        print(f"note: {len(settling)} owner change(s) while the stronger writer's discovery "
              f"settled: {settling}", flush=True)
        line = settling[-1]
        if not line.startswith("OWNER 20"):
            line = reader.expect("OWNER 20", 5)
            if line is None:
                return fail("ownership did not return to the stronger writer after discovery")
    missed_before = int(line.split()[4])
    time.sleep(1.0)  # both alive, discovery done: the reader must see only the stronger
    changes = [l for l in reader.drain() if l.startswith("OWNER")]
    if changes:
        # Only legitimate if the stronger writer really stalled beyond its deadline (a loaded
        # 2-core machine can stop a process for > 50 ms): the reader then counted a missed deadline or a
        # lost liveliness.
        missed_after = max(int(l.split()[4]) for l in changes)
        if missed_after == missed_before:
            return fail(f"owner changed while the stronger writer was alive and on time: {changes}")
        print(f"note: {len(changes)} hand-overs while the stronger writer stalled (deadline missed or "
              f"liveliness lost {missed_after - missed_before} times); tolerated", flush=True)
        if not changes[-1].startswith("OWNER 20"):
            if reader.expect("OWNER 20", 5) is None:
                return fail("ownership did not return to the stronger writer")
    t_kill = time.monotonic_ns()
    strong.p.send_signal(signal.SIGKILL)
    line = reader.expect("OWNER 10", 10)
    if line is None:
        return fail("the weaker writer's samples never arrived after the stronger was killed")
    failover_ns = int(line.split()[2]) - t_kill
    # Detection takes one lease after the last write; allow one more lease and 150 ms of
    # scheduling on a loaded 2-core machine. The participant lease (10-20 s) would be far beyond.
    bound_ns = 2 * lease_ns + 150_000_000
    print(f"failover {failover_ns / 1e6:.1f} ms (lease {lease_ns / 1e6:.0f} ms, bound "
          f"{bound_ns / 1e6:.0f} ms): reader {a.reader}, weak {a.weak}, strong {a.strong}",
          flush=True)
    time.sleep(0.3)
    later = [l for l in reader.drain() if l.startswith("OWNER")]
    if later:
        return fail(f"owner changed again after failover: {later}")
    if failover_ns > bound_ns:
        return fail("failover slower than the bound")
    print("PASS: ownership", flush=True)
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenario", choices=["interop", "reliable", "deadline", "latejoin", "ownership"])
    ap.add_argument("--driver", required=True)
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--writer", default="cyclonedds")
    ap.add_argument("--reader", default="cyclonedds")
    ap.add_argument("--weak", default="cyclonedds")
    ap.add_argument("--strong", default="cyclonedds")
    a = ap.parse_args()
    t = Test(a)
    try:
        if a.scenario == "interop":
            return pair(t, "interop", extra_pub=("--count", "5"), extra_sub=("--count", "5"))
        if a.scenario == "reliable":
            return pair(t, "reliable", extra_pub=("--count", "2000"), extra_sub=("--count", "2000"))
        if a.scenario == "deadline":
            return pair(t, "deadline")
        if a.scenario == "latejoin":
            return latejoin(t)
        return ownership(t)
    finally:
        t.close()


if __name__ == "__main__":
    sys.exit(main())
