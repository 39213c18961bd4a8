# tests/security: DDS Security on the command path (issue 20) and the vehicle/ground split over a
# lossy link.
# Unit: the security properties each vendor gets, and the refusals at start (no DDS traffic).
pendant_add_gtest(NAME dds_security_properties_test SOURCES security_properties_test.cpp
                  LINK pendant::dds CLI11::CLI11 LABELS unit dds security TIMEOUT 60)

# Whole-stack real-time runs like tests/integration: not in sanitizer builds (their bounds assume
# release-speed processes), serialised with the other stack runs.
if(NOT PENDANT_BUILD_TESTS OR PENDANT_SANITIZE)
  return()
endif()

add_executable(pendant_security_probe security_probe.cpp)
target_link_libraries(pendant_security_probe PRIVATE pendant::dds pendant::service
                      nlohmann_json::nlohmann_json CLI11::CLI11 pendant::warnings)

find_program(PENDANT_SECURITY_PYTHON NAMES python3 PATHS /usr/bin /bin NO_DEFAULT_PATH)
if(NOT PENDANT_SECURITY_PYTHON)
  find_program(PENDANT_SECURITY_PYTHON NAMES python3 REQUIRED)
endif()
set(_bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set(_out ${CMAKE_CURRENT_BINARY_DIR}/out)

# The whole stack secured against outside participants, on each vendor (a Fast DDS folder protects
# every topic with ENCRYPT: pendant-security). Settling bound: tests/integration's for pt/lqr (the
# offline settling time plus 2 s for the stack).
function(pendant_security_stack_test name dds domain)
  pendant_add_test(NAME ${name}
    COMMAND ${PENDANT_SECURITY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/security_test.py
            --root ${CMAKE_SOURCE_DIR} --bin ${_bin} --probe $<TARGET_FILE:pendant_security_probe>
            --out ${_out}/${name} --dds ${dds} --settle-bound 2.0 ${ARGN}
    LABELS integration security TIMEOUT 240)
  if(TEST ${name})
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77
      ENVIRONMENT "PENDANT_DOMAIN=${domain}"
      ${PENDANT_REALTIME_PROPERTIES})
  endif()
endfunction()
pendant_security_stack_test(security_stack_cyclonedds cyclonedds 190)
# Not registered on Fast DDS: its secured stack, with the probes or alone, at times never delivers
# some writers' samples (deploy/security/README.md); run it by hand with security_test.py --dds
# fastdds [--no-probes].

# The vehicle and the ground in two network namespaces over a lossy user-space link (root; skips
# with 77 otherwise): without security, with it (a folder made by pendant-security init, the ground
# as the operator), and with the vehicle watching the ground link.
function(pendant_multihost_test name domain)
  pendant_add_test(NAME ${name}
    COMMAND ${PENDANT_SECURITY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.py
            --root ${CMAKE_SOURCE_DIR} --bin ${_bin} --out ${_out}/${name} --dds cyclonedds ${ARGN}
    LABELS integration security TIMEOUT 240 REALTIME SKIPPABLE ENV PENDANT_DOMAIN=${domain})
endfunction()
pendant_multihost_test(multihost_cyclonedds 191)
pendant_multihost_test(multihost_secure_cyclonedds 193 --secure)
# With the vehicle watching the ground link (esc_output.ground_link_timeout_ms 2000, the ground's
# pendantctl heartbeat): the impaired link keeps it armed, the cut disarms it.
pendant_multihost_test(multihost_ground_link_cyclonedds 192 --ground-link-timeout-ms 2000)
