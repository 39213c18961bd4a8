# deploy/: what `cmake --install` places besides the binaries: the stack's configuration, the DDS QoS
# profiles (runtime/dds installs those), systemd units and the CAN bring-up helper.
#   <prefix>/bin/...                      executables (each target installs itself)
#   <sysconfdir>/pendant/pendant.yaml     the stack's configuration
#   <sysconfdir>/default/pendant          site settings for the units (vendor, domain, CAN, platform)
#   <prefix>/lib/systemd/system/          pendant.target, pendant-sim.target, one unit per process
#   <libexecdir>/pendant-can-up           brings up vcan0 or a real can0 at 1 Mbit/s
# Honours CMAKE_INSTALL_PREFIX and DESTDIR.
set(PENDANT_BIN_DIR ${CMAKE_INSTALL_FULL_BINDIR})
set(PENDANT_LIBEXEC_DIR ${CMAKE_INSTALL_FULL_LIBEXECDIR})
set(PENDANT_CONFIG_FILE ${CMAKE_INSTALL_FULL_SYSCONFDIR}/pendant/pendant.yaml)

file(GLOB units RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/systemd systemd/*.service systemd/*.target)
foreach(unit IN LISTS units)
  configure_file(systemd/${unit} ${CMAKE_CURRENT_BINARY_DIR}/systemd/${unit} @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/systemd/${unit} DESTINATION lib/systemd/system)
endforeach()
install(PROGRAMS systemd/pendant-can-up DESTINATION ${CMAKE_INSTALL_LIBEXECDIR})
install(FILES systemd/pendant.default DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/default RENAME pendant)
install(FILES config/pendant.yaml DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/pendant)
