#!/usr/bin/env python3
"""Does a secure Cyclone DDS 0.10 participant talk to a secure Fast DDS 2.9 one? Both GUID orders.

  bench/security/mixed_handshake.py [--bin build/release/bin] [--out out/mixed_handshake]
                                    [--seconds 20]

Which side sends the PKI-DH handshake request is decided by comparing the two participants' GUIDs,
and with DDS Security those are derived from each certificate's subject name (the "adjusted" GUID;
Cyclone: the side whose GUID is lower requests). So the order is fixed by the pair of identities,
and swapping which vendor holds which identity swaps it. Each pair here is pendant_security_probe
as the operator (writing arm requests, --attack) and as esc_output (reading them), once with Cyclone
as the operator and Fast DDS as esc_output, once the other way round; each with Cyclone's
IncludeOptionalFields off (the default) and on (a domain configuration that Fast DDS 2.9's
handshake parser wants). A pair works when the reader received arm requests. The folder's
dds_vendor file is removed, so runtime/dds lets both vendors start (it refuses a mixed system
otherwise). Prints a table and writes out/mixed_handshake/result.json. Run it in a network
namespace of its own (`unshare --net` with lo up).
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent


def cyclone_uri(sec, include_optional):
    """Pendant's Cyclone configuration plus a Security section (the QoS properties runtime/dds sets
    take precedence over its files; Cyclone reads IncludeOptionalFields only from here)."""
    base = ROOT / "deploy" / "dds" / "cyclonedds.xml"
    op = sec / "identities" / "operator"
    return (f"file://{base},<Domain><Security><Authentication>"
            f"<IdentityCA>file:{sec}/ca/ca.pem</IdentityCA>"
            f"<IdentityCertificate>file:{op}/cert.pem</IdentityCertificate>"
            f"<PrivateKey>file:{op}/key.pem</PrivateKey>"
            f"<IncludeOptionalFields>{'true' if include_optional else 'false'}"
            "</IncludeOptionalFields></Authentication><AccessControl>"
            f"<Governance>file:{sec}/governance.p7s</Governance>"
            f"<PermissionsCA>file:{sec}/ca/ca.pem</PermissionsCA>"
            f"<Permissions>file:{op}/permissions.p7s</Permissions>"
            "</AccessControl></Security></Domain>")


def probe(args, sec, vendor, identity, attack, domain, include_optional, log):
    env = dict(os.environ, PENDANT_DDS=vendor, PENDANT_DOMAIN=str(domain),
               PENDANT_SECURITY_DIR=str(sec), PENDANT_SECURITY_IDENTITY=identity)
    env.pop("CYCLONEDDS_URI", None)
    if vendor == "cyclonedds" and include_optional:
        env["CYCLONEDDS_URI"] = cyclone_uri(sec, True)
    argv = [str(Path(args.bin) / "pendant_security_probe"), "--seconds", str(args.seconds)]
    if attack:
        argv.append("--attack")
    # stdout to a file: Fast DDS prints its log lines there too, around the probe's JSON.
    return subprocess.Popen(argv, env=env, stdout=open(str(log) + ".out", "w"),
                            stderr=open(log, "w"), text=True)


def probe_json(path):
    """The probe's JSON document (a "{" line to a "}" line) among the vendor's log lines."""
    lines = Path(path).read_text().splitlines()
    try:
        start = max(i for i, s in enumerate(lines) if s == "{")
        end = max(i for i, s in enumerate(lines) if s == "}")
    except ValueError:
        return ""
    return "\n".join(lines[start:end + 1])


def read_json_line_block(p, timeout):
    """The probe's JSON (it flushes it before deleting its participant, which may hang)."""
    import selectors
    sel = selectors.DefaultSelector()
    sel.register(p.stdout, selectors.EVENT_READ)
    text, depth, end = "", 0, time.monotonic() + timeout
    while time.monotonic() < end:
        if not sel.select(timeout=0.5):
            continue
        line = p.stdout.readline()
        if not line:
            break
        text += line
        depth += line.count("{") - line.count("}")
        if text.strip() and depth == 0:
            break
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(ROOT / "build" / "release" / "bin"))
    ap.add_argument("--out", default=str(ROOT / "out" / "mixed_handshake"))
    ap.add_argument("--seconds", type=float, default=20.0)
    args = ap.parse_args()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    sec = out / "security"
    subprocess.run([sys.executable, str(ROOT / "deploy" / "security" / "pendant-security"), "init",
                    str(sec), "--force", "--name", "mixed", "--identities", "operator,esc_output"],
                   check=True, stdout=subprocess.DEVNULL)
    (sec / "dds_vendor").unlink()
    cases = []
    domain = 60
    for include_optional in (False, True):
        for writer_vendor, reader_vendor in (("cyclonedds", "fastdds"), ("fastdds", "cyclonedds"),
                                             ("cyclonedds", "cyclonedds"), ("fastdds", "fastdds")):
            if include_optional and writer_vendor == reader_vendor:
                continue
            domain += 1
            tag = f"{writer_vendor}-op_{reader_vendor}-esc{'_opt' if include_optional else ''}"
            r = probe(args, sec, reader_vendor, "esc_output", False, domain, include_optional,
                      out / f"{tag}_reader.log")
            w = probe(args, sec, writer_vendor, "operator", True, domain, include_optional,
                      out / f"{tag}_writer.log")
            cases.append((tag, writer_vendor, reader_vendor, include_optional, w, r))
        # Pairs of one round run at once, each on a domain of its own.
        results = []
        for tag, wv, rv, opt, w, r in cases:
            deadline = time.monotonic() + args.seconds + 30
            for p in (w, r):
                try:
                    p.wait(max(0.1, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:  # a participant's deletion hung: JSON is out
                    p.kill()
                    p.wait()
            wo = probe_json(out / f"{tag}_writer.log.out")
            ro = probe_json(out / f"{tag}_reader.log.out")
            try:
                got = {e["what"]: e for e in json.loads(ro)["entities"]}["read pendant/commands/arm"]
                sent = {e["what"]: e for e in json.loads(wo)["entities"]}["write pendant/commands/arm"]
                row = {"case": tag, "operator (writer)": wv, "esc_output (reader)": rv,
                       "IncludeOptionalFields": opt, "arm requests written": sent.get("samples"),
                       "received": got.get("marked"), "matched": got.get("matched"),
                       "works": bool(got.get("marked"))}
            except (ValueError, KeyError, TypeError):
                row = {"case": tag, "operator (writer)": wv, "esc_output (reader)": rv,
                       "IncludeOptionalFields": opt, "error": "probe output unreadable (see logs)"}
            results.append(row)
            print(json.dumps(row), flush=True)
        cases = []
        with open(out / "result.json", "a") as f:
            f.write(json.dumps(results) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
