#!/usr/bin/python3
"""esc_output and the simulated ESC nodes on one bus (run inside launch/with-bus): unfinished
DroneCAN transfers are counted in the health of both, and esc_output's ESC telemetry flags ESCs that
stop reporting (issue 21).

esc_output and esc_nodes (the 6 simulated ESC nodes of pt, node ids 20..25, esc.Status at 50 Hz;
what plant_sim --remote-escs reports as its bus counters in the main job, and the same decoder
counting as plant_sim's own nodes) run with --can vcan0; plant_sim itself is not started: at 1 kHz
it starves a user-mode-linux guest on a loaded host. With cansend the test injects, from foreign
nodes:
  - the first frame of a 3-frame esc.Status from nodes 42, 44, 46, never finished: timed out after
    the decoders' 2 s transfer timeout;
  - the first frame of a RawCommand from nodes 43, 45, 47 (8 ESCs, transfer id 1), then each
    node's next transfer (id 2) whole: the first is interrupted, the second decodes.
It asserts from `pendantctl snapshot`:
  - esc_output's and esc_nodes' malformed_rx rise by at least the 6 injected (a user-mode-linux
    guest on a loaded host can add real ones: a sender stalled for seconds mid-transfer times out
    at the receiver; the figure is printed);
  - esc_output's telemetry has the 6 ESCs, each reporting, from node 20 + index;
  - after esc_nodes is stopped (SIGSTOP) for longer than esc_output's status timeout (set to 2 s in
    the test's config), every ESC is STOPPED REPORTING, and `pendantctl status --once` prints the
    flag and the configured timeout.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "launch"))
from pendant_launch import config  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    binp = Path(args.bin)
    env = dict(os.environ)
    env.setdefault("PENDANT_DOMAIN", "173")
    # The vehicle's config with a status timeout of its own (services.esc_output.esc_status_timeout_ms,
    # 500 by default): 2 s, longer than a loaded host stalls this guest, so a live ESC reads as
    # reporting; the stop below lasts longer. The default scheduler: the vehicle's real-time
    # profile locks more memory than this guest has (with-bus: 384 MB).
    config.write(out, overlays=(), name="pendant.yaml", settings={"services": {"esc_output": {
        "esc_status_timeout_ms": 2000,
        "realtime": {"lock_memory": False, "fifo_priority": 0}}}})
    env["PENDANT_CONFIG"] = str(out / "pendant.yaml")
    env.setdefault("PENDANT_FASTDDS_TRANSPORT", "udp")
    failures = []

    def check(ok, what):
        print(("ok   " if ok else "FAIL ") + what, flush=True)
        if not ok:
            failures.append(what)

    def encode(*words):
        r = subprocess.run([str(binp / "pendant-can"), "encode", *words], capture_output=True,
                           text=True, check=True)
        return r.stdout.split()

    def snapshot(name, listen="2.0"):
        path = out / name
        subprocess.run([str(binp / "pendantctl"), "snapshot", "--out", str(path), "--listen", listen],
                       env=env, timeout=60, check=False)
        return json.loads(path.read_text()) or {}

    procs = {}
    for name, argv in (("esc_output", [str(binp / "esc_output"), "--platform", "pt", "--can", "vcan0"]),
                       ("esc_nodes", [str(binp / "esc_nodes"), "--platform", "pt", "--can", "vcan0"])):
        procs[name] = subprocess.Popen(argv, env=env, stdout=open(out / f"{name}.log", "w"),
                                       stderr=subprocess.STDOUT)
    try:
        r = subprocess.run([str(binp / "pendantctl"), "wait", "--ready", "esc_output,esc_nodes",
                            "--timeout", "40"], env=env, timeout=60)
        check(r.returncode == 0, "esc_output and esc_nodes report active")
        # The baseline: a service that starts while another's multi-frame transfer is on the bus
        # sees its tail without a start (missing start); only what the injection adds is judged.
        base = snapshot("services_before.json").get("services", {})
        frames = []
        for node in (42, 44, 46):
            frames.append(encode("status", "--node", str(node), "--priority", "24",
                                 "--transfer-id", "3", "--voltage", "16")[0])
        for node in (43, 45, 47):
            frames.append(encode("rawcommand", "--node", str(node), "--priority", "16",
                                 "--transfer-id", "1", "1,2,3,4,5,6,7,8")[0])
            frames += encode("rawcommand", "--node", str(node), "--priority", "16",
                             "--transfer-id", "2", "0,0,0,0,0,0,0,0")
        for frame in frames:
            subprocess.run(["cansend", "vcan0", frame], check=True)
        time.sleep(3.0)  # > the 2 s transfer timeout, and a few health reports
        snap = snapshot("services.json")
        svc = snap.get("services", {})
        for name in ("esc_output", "esc_nodes"):
            before = base.get(name, {}).get("counters", {}).get("malformed_rx")
            got = svc.get(name, {}).get("counters", {}).get("malformed_rx")
            added = None if got is None or before is None else got - before
            check(added is not None and added >= 6,
                  f"{name} malformed_rx +6 or more (3 timed out, 3 interrupted): {before} -> {got}")
        esc = snap.get("esc", [])
        check(len(esc) == 6, f"ESC telemetry lists pt's 6 ESCs: {len(esc)}")
        check(all(e["reporting"] and e["node_id"] == 20 + e["index"] and e["status_received"] > 0
                  for e in esc),
              "each ESC reporting, from node 20 + index: "
              + ", ".join(f"{e['index']}:{e['node_id']}:{e['state']}" for e in esc))
        procs["esc_nodes"].send_signal(signal.SIGSTOP)  # the ESC nodes go silent
        time.sleep(3.0)
        snap = snapshot("services_stopped.json", listen="1.5")
        esc = snap.get("esc", [])
        check(len(esc) == 6 and all(e["state"] == "STOPPED REPORTING" for e in esc),
              "every ESC STOPPED REPORTING once esc_nodes is stopped: "
              + ", ".join(e["state"] for e in esc))
        table = subprocess.run([str(binp / "pendantctl"), "status", "--once", "--interval", "5"],
                               env=env,
                               capture_output=True, text=True, timeout=60).stdout
        (out / "status.txt").write_text(table)
        check(table.count("STOPPED REPORTING") == 6 and "timeout 2000 ms" in table,
              "pendantctl status flags the 6 ESCs, with the configured 2000 ms timeout")
        procs["esc_nodes"].send_signal(signal.SIGCONT)
    finally:
        for p in procs.values():
            p.send_signal(signal.SIGCONT)
            p.send_signal(signal.SIGTERM)
        for name, p in procs.items():
            try:
                rc = p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                rc = p.wait()
            check(rc == 0, f"{name} stopped cleanly (status {rc})")
    if failures:
        print(f"{len(failures)} check(s) failed; logs in {out}")
        return 1
    print("unfinished transfers and ESC telemetry OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
