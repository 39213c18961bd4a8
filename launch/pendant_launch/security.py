"""`--secure [DIR]`: DDS Security for every process of a run and for its operator's pendantctl.

The run option itself is in launch/stack.yaml (env PENDANT_SECURITY_DIR for all processes); this
module checks it before anything starts: one vendor only (no secure handshake between Cyclone DDS
0.10 and Fast DDS 2.9: deploy/security/README.md, 'Mixed vendors'), and a security folder made by
deploy/security/pendant-security (made here for a development run when missing; a vehicle's comes
from the authority, see that README). pendantctl presents the `operator` identity by itself.
"""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "deploy" / "security" / "pendant-security"
ENV = "PENDANT_SECURITY_DIR"


def prepare(opts, log=print):
    """Resolves opts.options['secure'] to an absolute folder (made when missing); raises ValueError
    for --dds mixed or a folder that secures another vendor. No-op without --secure."""
    value = (opts.options or {}).get("secure")
    if not value:
        return None
    if opts.dds not in ("cyclonedds", "fastdds"):
        raise ValueError(f"--secure with --dds {opts.dds}: DDS Security handshakes between Cyclone "
                         "DDS 0.10 and Fast DDS 2.9 fail (deploy/security/README.md, 'Mixed "
                         "vendors'); a secured stack runs one vendor")
    if opts.dds == "fastdds":
        log("--secure --dds fastdds: warning: secured Fast DDS 2.9.1 at times leaves a "
            "writer-reader pair without delivery and logs nothing (deploy/security/README.md); "
            "Cyclone DDS is the vendor to secure a vehicle with")
    d = Path(value).resolve()
    if not (d / "ca" / "ca.pem").exists():
        log(f"--secure: no security folder at {d}; making one (pendant-security init)")
        subprocess.run([sys.executable, str(TOOL), "init", str(d), "--dds", opts.dds], check=True)
    vendor_file = d / "dds_vendor"
    wanted = vendor_file.read_text().strip() if vendor_file.exists() else opts.dds
    if wanted != opts.dds:
        raise ValueError(f"--secure {d} secures a {wanted} system ({vendor_file}), not --dds "
                         f"{opts.dds}: a secured stack runs one vendor")
    opts.options["secure"] = str(d)
    return d
