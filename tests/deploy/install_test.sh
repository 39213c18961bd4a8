#!/bin/bash
# Installs the build into a temporary DESTDIR (prefix /usr, and /opt/pendant to check the other
# sysconfdir rule), checks the tree against the layout deploy/CMakeLists.txt promises, checks that
# the units point at what was installed, and runs `systemd-analyze verify` on the installed units.
#
#   tests/deploy/install_test.sh BUILD_DIR
#
# systemd-analyze verify checks that every ExecStart= binary exists at its absolute path, so the
# installed units are verified as copies whose absolute install paths are rewritten into the
# DESTDIR (nothing else changes); verify's warnings (unknown settings, bad values) fail the test too,
# not only its exit status.
set -euo pipefail
build="$(cd "${1:?usage: install_test.sh BUILD_DIR}" && pwd)"
work="$(mktemp -d "${build}/install-test.XXXXXX")"
trap 'rm -rf "${work}"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

services=(imu_ingest estimator controller esc_output plant_sim)
binaries=("${services[@]}" pendantctl pendant-record pendant-composed)
units=(pendant.target pendant-sim.target pendant-vcan.service)
for s in "${services[@]}"; do units+=("pendant-${s}.service"); done
units+=(pendant-controller-standby.service pendant-record.service)
units+=(pendant-composed.service pendant-composed.target)

check_tree() {  # root prefix sysconf
  local root="$1" prefix="$2" sysconf="$3"
  for b in "${binaries[@]}"; do
    [[ -x "${root}${prefix}/bin/${b}" ]] || fail "${prefix}/bin/${b} not installed (or not executable)"
  done
  for u in "${units[@]}"; do
    [[ -f "${root}${prefix}/lib/systemd/system/${u}" ]] || fail "unit ${u} not installed"
  done
  [[ -x "${root}${prefix}/libexec/pendant-can-up" ]] || fail "libexec/pendant-can-up missing"
  for x in cyclonedds_profiles.xml fastdds_profiles.xml; do
    [[ -f "${root}${prefix}/share/pendant/dds/${x}" ]] || fail "share/pendant/dds/${x} missing"
  done
  [[ -f "${root}${sysconf}/pendant/pendant.yaml" ]] || fail "${sysconf}/pendant/pendant.yaml missing"
  [[ -f "${root}${sysconf}/default/pendant" ]] || fail "${sysconf}/default/pendant missing"
  # The units name the installed paths: no template left, no build or source tree path.
  local unitdir="${root}${prefix}/lib/systemd/system"
  ! grep -n '@[A-Z_]*@' "${unitdir}"/pendant* || fail "unsubstituted @VARIABLE@ in a unit"
  ! grep -n "${build}" "${unitdir}"/pendant* || fail "a unit points into the build dir"
  for s in "${services[@]}"; do
    grep -q "^ExecStart=${prefix}/bin/${s} " "${unitdir}/pendant-${s}.service" ||
      fail "pendant-${s}.service does not start ${prefix}/bin/${s}"
    grep -q "^EnvironmentFile=-${sysconf}/default/pendant$" "${unitdir}/pendant-${s}.service" ||
      fail "pendant-${s}.service does not read ${sysconf}/default/pendant"
    grep -q "^Environment=PENDANT_CONFIG=${sysconf}/pendant/pendant.yaml$" \
      "${unitdir}/pendant-${s}.service" || fail "pendant-${s}.service: PENDANT_CONFIG"
    grep -q "^Restart=on-failure$" "${unitdir}/pendant-${s}.service" ||
      fail "pendant-${s}.service: no Restart=on-failure"
    # The limits that let a service apply the config's real-time profile without root.
    grep -q "^LimitRTPRIO=99$" "${unitdir}/pendant-${s}.service" || fail "pendant-${s}: no LimitRTPRIO"
    if [[ "${s}" != plant_sim ]]; then
      grep -q "^LimitMEMLOCK=infinity$" "${unitdir}/pendant-${s}.service" ||
        fail "pendant-${s}: no LimitMEMLOCK"
    fi
  done
  grep -q "^ExecStart=${prefix}/bin/controller .* --standby " \
    "${unitdir}/pendant-controller-standby.service" || fail "the standby unit does not run --standby"
  # The composed form: one process for the four services, reading the same site settings.
  local composed="${unitdir}/pendant-composed.service"
  grep -q "^ExecStart=${prefix}/bin/pendant-composed " "${composed}" ||
    fail "pendant-composed.service does not start ${prefix}/bin/pendant-composed"
  for s in esc_output controller estimator imu_ingest; do
    grep -q "^ExecStart=.* --node \"${s}[ \"]" "${composed}" ||
      fail "pendant-composed.service runs no ${s} node"
  done
  grep -q "^EnvironmentFile=-${sysconf}/default/pendant$" "${composed}" ||
    fail "pendant-composed.service does not read ${sysconf}/default/pendant"
  grep -q "^Environment=PENDANT_CONFIG=${sysconf}/pendant/pendant.yaml$" "${composed}" ||
    fail "pendant-composed.service: PENDANT_CONFIG"
  # The installed binary runs (links and starts from the installed path).
  "${root}${prefix}/bin/pendantctl" --help >/dev/null || fail "installed pendantctl does not run"
}

verify_units() {  # root prefix sysconf
  local root="$1" prefix="$2" sysconf="$3" copy="${work}/verify$2"
  mkdir -p "${copy}"
  for u in "${units[@]}"; do
    sed -e "s#=${prefix}/#=${root}${prefix}/#g" \
        -e "s#EnvironmentFile=-${sysconf}/#EnvironmentFile=-${root}${sysconf}/#" \
        "${root}${prefix}/lib/systemd/system/${u}" > "${copy}/${u}"
  done
  local out
  out="$(systemd-analyze verify --man=no --generators=no "${copy}"/* 2>&1)" ||
    fail "systemd-analyze verify failed: ${out}"
  [[ -z "${out}" ]] || fail "systemd-analyze verify reported: ${out}"
}

# prefix /usr: binaries in /usr/bin, config in /etc (Debian's layout)
DESTDIR="${work}/usr-root" cmake --install "${build}" --prefix /usr >"${work}/install-usr.log"
check_tree "${work}/usr-root" /usr /etc
verify_units "${work}/usr-root" /usr /etc
# prefix /opt/pendant: config in /etc/opt/pendant (GNU rule)
DESTDIR="${work}/opt-root" cmake --install "${build}" --prefix /opt/pendant >"${work}/install-opt.log"
check_tree "${work}/opt-root" /opt/pendant /etc/opt/pendant
verify_units "${work}/opt-root" /opt/pendant /etc/opt/pendant
# Nothing outside DESTDIR: every installed file is under it.
grep -v "^-- Installing: ${work}/usr-root/\|^-- Up-to-date: ${work}/usr-root/\|^-- Install configuration" \
  "${work}/install-usr.log" && fail "cmake --install wrote outside DESTDIR"
echo "install tree and units OK (prefix /usr and /opt/pendant; systemd-analyze verify clean)"
