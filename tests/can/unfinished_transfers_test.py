#!/usr/bin/python3
"""esc_output and plant_sim on one bus (run inside deploy/with-vcan): unfinished DroneCAN transfers
are counted in both services' health, and esc_output's ESC telemetry flags ESCs that stop reporting
(issue 21).

Both services run with --can vcan0 (plant_sim hosts the 6 simulated ESC nodes of pt, node ids
20..25, which send esc.Status at 50 Hz). With cansend the test injects, from foreign nodes:
  - the first frame of a 3-frame esc.Status from node 42, never finished: timed out after the
    decoders' 2 s transfer timeout;
  - the first frame of a RawCommand from node 43 (8 ESCs, transfer id 1), then that node's next
    transfer (id 2) whole: the first is interrupted, the second decodes.
It asserts from `pendantctl snapshot`:
  - esc_output's and plant_sim's malformed_rx are exactly 2 (nothing else on the bus is malformed);
  - esc_output's telemetry has the 6 ESCs, each reporting, from node 20 + index;
  - after plant_sim is stopped (SIGSTOP) for longer than esc_output's status timeout (500 ms), every
    ESC is STOPPED REPORTING, and `pendantctl status --once` prints the flag.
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
    env["PENDANT_CONFIG"] = str(ROOT / "deploy" / "config" / "pendant.yaml")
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
        return json.loads(path.read_text())

    procs = {}
    for name, argv in (("esc_output", [str(binp / "esc_output"), "--platform", "pt", "--can", "vcan0"]),
                       ("plant_sim", [str(binp / "plant_sim"), "--platform", "pt", "--can", "vcan0"])):
        procs[name] = subprocess.Popen(argv, env=env, stdout=open(out / f"{name}.log", "w"),
                                       stderr=subprocess.STDOUT)
    try:
        r = subprocess.run([str(binp / "pendantctl"), "wait", "--ready", "esc_output,plant_sim",
                            "--timeout", "40"], env=env, timeout=60)
        check(r.returncode == 0, "esc_output and plant_sim report active")
        status = encode("status", "--node", "42", "--priority", "24", "--transfer-id", "3",
                        "--voltage", "16")
        first = encode("rawcommand", "--node", "43", "--priority", "16", "--transfer-id", "1",
                       "1,2,3,4,5,6,7,8")
        second = encode("rawcommand", "--node", "43", "--priority", "16", "--transfer-id", "2",
                        "0,0,0,0,0,0,0,0")
        for frame in [status[0], first[0], *second]:
            subprocess.run(["cansend", "vcan0", frame], check=True)
        time.sleep(3.0)  # > the 2 s transfer timeout, and a few health reports
        snap = snapshot("services.json")
        svc = snap.get("services", {})
        for name in ("esc_output", "plant_sim"):
            got = svc.get(name, {}).get("counters", {}).get("malformed_rx")
            check(got == 2, f"{name} malformed_rx == 2 (1 timed out, 1 interrupted): {got}")
        esc = snap.get("esc", [])
        check(len(esc) == 6, f"ESC telemetry lists pt's 6 ESCs: {len(esc)}")
        check(all(e["reporting"] and e["node_id"] == 20 + e["index"] and e["status_received"] > 0
                  for e in esc),
              "each ESC reporting, from node 20 + index: "
              + ", ".join(f"{e['index']}:{e['node_id']}:{e['state']}" for e in esc))
        procs["plant_sim"].send_signal(signal.SIGSTOP)  # the ESC nodes go silent
        time.sleep(1.5)
        snap = snapshot("services_stopped.json", listen="1.5")
        esc = snap.get("esc", [])
        check(len(esc) == 6 and all(e["state"] == "STOPPED REPORTING" for e in esc),
              "every ESC STOPPED REPORTING once plant_sim is stopped: "
              + ", ".join(e["state"] for e in esc))
        table = subprocess.run([str(binp / "pendantctl"), "status", "--once"], env=env,
                               capture_output=True, text=True, timeout=60).stdout
        (out / "status.txt").write_text(table)
        check(table.count("STOPPED REPORTING") == 6, "pendantctl status flags the 6 ESCs")
        procs["plant_sim"].send_signal(signal.SIGCONT)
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
