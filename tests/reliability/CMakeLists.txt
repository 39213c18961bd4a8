# tests/reliability: faults and bad input at process level (label `reliability`). The CAN ones run
# through deploy/with-vcan (VCAN) and assert from candump -L logs of the bus.
add_executable(pendant_fault_injector fault_injector.cpp)
target_link_libraries(pendant_fault_injector PRIVATE pendant::dds pendant::rt CLI11::CLI11 pendant::warnings)

find_program(PENDANT_TEST_PYTHON NAMES python3 REQUIRED)
set(_bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set(_out ${CMAKE_CURRENT_BINARY_DIR}/out)

# esc_output's watchdogs (stale estimate, NaN, Inf, latch, re-arm) from the CAN frames.
pendant_add_test(NAME reliability_esc_watchdog
  COMMAND ${PENDANT_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/esc_watchdog_test.py
          --bin ${_bin} --out ${_out}/esc_watchdog
  LABELS reliability can VCAN TIMEOUT 100)
# The light twin of the failover (esc_output + two always-publishing stand-in controllers, in one
# guest): esc_output's own arbitration of two full streams, from the CAN frames.
pendant_add_test(NAME reliability_standby_failover
  COMMAND ${PENDANT_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/standby_test.py
          --bin ${_bin} --out ${_out}/standby_failover
  LABELS reliability can VCAN TIMEOUT 120)
if(TEST reliability_standby_failover)
  set_tests_properties(reliability_standby_failover PROPERTIES
    ENVIRONMENT "PENDANT_DOMAIN=160" RESOURCE_LOCK ${PENDANT_REALTIME_LOCK})
endif()

# Whole-stack guests (failover, process faults) need more CPU than one user-mode-linux guest gets
# on this 2-core VM (tests/integration/CMakeLists.txt says why): registered where the kernel has
# vcan, or with -DPENDANT_UML_STACK_TESTS=ON.
execute_process(COMMAND ${CMAKE_SOURCE_DIR}/deploy/with-vcan --mode OUTPUT_VARIABLE _can_mode
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
option(PENDANT_UML_STACK_TESTS "Register the whole-stack CAN tests inside user-mode-linux" OFF)
if(_can_mode STREQUAL "native-vcan" OR PENDANT_UML_STACK_TESTS)
  set(_whole_stack_can ON)
endif()

# Where the kernel has no vcan, the CAN tests of the whole stack run with esc_output and the bus in a
# user-mode-linux guest linked to the native rest (deploy/stack --esc-in-uml, as
# stack_watchdog_disarm_pt; root and /dev/net/tun, else skipped).
# pendant_uml_esc_test(<name> <script> <domain>)
function(pendant_uml_esc_test name script domain)
  # /usr/bin/python3, not a pyenv shim: the guest runs the clock probe with the same interpreter
  # (the variable is cached; tests/integration looks it up the same way).
  find_program(PENDANT_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin /bin NO_DEFAULT_PATH)
  set(python ${PENDANT_SYSTEM_PYTHON})
  if(NOT python)
    set(python ${PENDANT_TEST_PYTHON})
  endif()
  string(REGEX REPLACE "^reliability_" "" folder ${name})
  pendant_add_test(NAME ${name}
    COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/${script} --bus uml-esc
            --bin ${_bin} --out ${_out}/${folder}
    LABELS reliability integration vcan TIMEOUT 180)
  if(TEST ${name})
    set_tests_properties(${name} PROPERTIES
      ENVIRONMENT "PENDANT_DOMAIN=${domain}" SKIP_RETURN_CODE 77 RESOURCE_LOCK ${PENDANT_REALTIME_LOCK})
  endif()
endfunction()

# Hot-standby failover: SIGKILL the active controller mid-run (closed loop, pt/LQR, whole stack).
# In the guest the standby's gate keeps esc_output at one command stream.
if(NOT _whole_stack_can)
  pendant_uml_esc_test(reliability_controller_failover failover_test.py 157)
endif()
if(_whole_stack_can)
pendant_add_test(NAME reliability_controller_failover
  COMMAND ${PENDANT_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/failover_test.py
          --bin ${_bin} --out ${_out}/controller_failover
  LABELS reliability integration VCAN TIMEOUT 160)
if(TEST reliability_controller_failover)
  # One whole-stack guest at a time (the lock tests/integration uses): parallel guests starve.
  set_tests_properties(reliability_controller_failover PROPERTIES
    ENVIRONMENT "PENDANT_VCAN_TIMEOUT=150;PENDANT_UML_MEM=1024M" RESOURCE_LOCK ${PENDANT_REALTIME_LOCK})
endif()
endif()

# The same failover and process faults natively without a bus (every kernel; the closed loop keeps
# 500 Hz here, unlike inside user-mode-linux): zero thrust, command gaps and recovery are timed from
# esc_output's MotorThrusts reports as a DDS listener receives them. Not in sanitizer builds: the
# loop must keep real time.
# pendant_stack_fault_dds_test(<name> <script> <domain> <timeout s>)
function(pendant_stack_fault_dds_test name script domain timeout)
  if(NOT TARGET pendant_stack_recorder OR PENDANT_SANITIZE)
    return()
  endif()
  pendant_add_test(NAME ${name}
    COMMAND ${PENDANT_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script} --bus dds
            --recorder $<TARGET_FILE:pendant_stack_recorder> --bin ${_bin} --out ${_out}/${name}
    LABELS reliability integration TIMEOUT ${timeout})
  if(TEST ${name})
    set_tests_properties(${name} PROPERTIES
      ENVIRONMENT "PENDANT_DOMAIN=${domain}" RESOURCE_LOCK ${PENDANT_REALTIME_LOCK})
  endif()
endfunction()
pendant_stack_fault_dds_test(reliability_controller_failover_dds failover_test.py 158 160)
pendant_stack_fault_dds_test(reliability_process_faults_dds process_faults_test.py 159 200)

# Bad input at the process boundary, native (DDS on loopback, no CAN): bad YAML files make every
# service exit 2 naming file, field and value before it is active; an unknown controller from
# pendantctl is refused and the running law stays.
pendant_add_test(NAME reliability_bad_config
  COMMAND ${PENDANT_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.py config
          --bin ${_bin} --out ${_out}/bad_config --domain 153
  LABELS reliability TIMEOUT 60)
pendant_add_test(NAME reliability_unknown_controller
  COMMAND ${PENDANT_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.py controller
          --bin ${_bin} --out ${_out}/unknown_controller --domain 154
  LABELS reliability dds TIMEOUT 90)

# Process faults: SIGKILL each service in turn under `deploy/stack up` supervision. Where the
# kernel has no vcan: `stack up --esc-in-uml` (esc_output and the bus in a user-mode-linux guest;
# root, else skipped), killing the native services (esc_output lives in the guest; the DDS-only
# twin below kills it too).
if(NOT _whole_stack_can)
  pendant_uml_esc_test(reliability_process_faults process_faults_test.py 162)
endif()
if(_whole_stack_can)
pendant_add_test(NAME reliability_process_faults
  COMMAND ${PENDANT_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/process_faults_test.py
          --bin ${_bin} --out ${_out}/process_faults
  LABELS reliability integration VCAN TIMEOUT 240)
if(TEST reliability_process_faults)
  set_tests_properties(reliability_process_faults PROPERTIES
    ENVIRONMENT "PENDANT_VCAN_TIMEOUT=230;PENDANT_UML_MEM=1024M" RESOURCE_LOCK ${PENDANT_REALTIME_LOCK})
endif()
endif()
add_executable(pendant_sensor_injector sensor_injector.cpp)
target_link_libraries(pendant_sensor_injector PRIVATE pendant::dds CLI11::CLI11
  nlohmann_json::nlohmann_json pendant::warnings)
pendant_add_test(NAME reliability_bad_sensors
  COMMAND ${PENDANT_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.py sensors
          --bin ${_bin} --out ${_out}/bad_sensors --domain 156
  LABELS reliability dds TIMEOUT 90)
