# tests/deploy: `cmake --install` into a temporary DESTDIR, the installed tree, and
# `systemd-analyze verify` on the installed units (Debian's systemd package).
pendant_add_test(NAME deploy_install_test
                 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR}
                 LABELS unit deploy TIMEOUT 120)
