# deploy/: what `cmake --install` places besides the binaries: the stack's configuration, the DDS QoS
# profiles (runtime/dds installs those to <prefix>/share/pendant/dds, where <prefix>/bin/<exe> finds
# them), systemd units and the CAN bring-up helper.
#   <prefix>/bin/...                        executables (each target installs itself), pendant-security
#   <sysconf>/pendant/pendant.yaml          the stack's configuration
#   <sysconf>/default/pendant               site settings for the units (vendor, domain, CAN, platform)
#   <prefix>/lib/systemd/system/            pendant.target, pendant-sim.target, one unit per process,
#                                           pendant-vcan.service
#   <prefix>/<libexecdir>/pendant-can-up    brings up vcan0 or a real can0 at 1 Mbit/s
# <sysconf> is /etc for the prefix /usr, /etc/opt/... for /opt/..., else <prefix>/etc (the GNU
# rule). Paths are resolved at install time, so both CMAKE_INSTALL_PREFIX (configure) and
# `cmake --install --prefix P` work; DESTDIR is honoured (tests/deploy checks both).
file(GLOB units RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/systemd systemd/*.service systemd/*.target)
list(SORT units)

set(install_code [=[
set(_prefix "${CMAKE_INSTALL_PREFIX}")
if(_prefix STREQUAL "/usr")
  set(_sysconf "/etc")
elseif(_prefix MATCHES "^/opt/")
  set(_sysconf "/etc${_prefix}")
else()
  set(_sysconf "${_prefix}/@SYSCONFDIR@")
endif()
# The variables the unit templates use.
set(PENDANT_BIN_DIR "${_prefix}/@BINDIR@")
set(PENDANT_LIBEXEC_DIR "${_prefix}/@LIBEXECDIR@")
set(PENDANT_SYSCONF_DIR "${_sysconf}")
set(PENDANT_CONFIG_FILE "${_sysconf}/pendant/pendant.yaml")
set(_stage "@STAGE@")
file(MAKE_DIRECTORY "${_stage}")
foreach(_unit IN ITEMS @UNITS@)
  configure_file("@SRC@/systemd/${_unit}" "${_stage}/${_unit}" @ONLY)
  file(INSTALL "${_stage}/${_unit}" DESTINATION "${_prefix}/lib/systemd/system")
endforeach()
file(INSTALL "@SRC@/systemd/pendant-can-up" DESTINATION "${_prefix}/@LIBEXECDIR@"
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
     WORLD_EXECUTE)
file(INSTALL "@SRC@/config/pendant.yaml" DESTINATION "${_sysconf}/pendant")
file(INSTALL "@SRC@/systemd/pendant.default" DESTINATION "${_sysconf}/default"
     RENAME pendant)
]=])
string(REPLACE "@SYSCONFDIR@" "${CMAKE_INSTALL_SYSCONFDIR}" install_code "${install_code}")
string(REPLACE "@BINDIR@" "${CMAKE_INSTALL_BINDIR}" install_code "${install_code}")
string(REPLACE "@LIBEXECDIR@" "${CMAKE_INSTALL_LIBEXECDIR}" install_code "${install_code}")
string(REPLACE "@STAGE@" "${CMAKE_CURRENT_BINARY_DIR}/systemd-staged" install_code "${install_code}")
string(REPLACE "@SRC@" "${CMAKE_CURRENT_SOURCE_DIR}" install_code "${install_code}")
string(REPLACE "@UNITS@" "${units}" install_code "${install_code}")
install(CODE "${install_code}")
# The DDS Security tool (deploy/security/README.md): run where the authority's key is kept.
install(PROGRAMS ${CMAKE_CURRENT_SOURCE_DIR}/security/pendant-security
        DESTINATION ${CMAKE_INSTALL_BINDIR})
