# tests/reliability: faults and bad input at process level (label `reliability`). The CAN ones time
# esc_output's RawCommands from candump -L logs of the bus; their twins without a bus time its
# MotorThrusts reports as a DDS listener receives them. Timing bounds are strict natively; on the
# guest bus (and inside launch/with-bus's guest) they add its scheduling allowance, printed beside
# each figure. A test that cannot judge on this machine (no such bus, a host too slow for the
# claim) exits 77 with the reason and the figure: SKIPPABLE.
add_executable(pendant_fault_injector fault_injector.cpp)
target_link_libraries(pendant_fault_injector PRIVATE pendant::dds pendant::rt CLI11::CLI11 pendant::warnings)
add_executable(pendant_sensor_injector sensor_injector.cpp)
target_link_libraries(pendant_sensor_injector PRIVATE pendant::dds CLI11::CLI11
  nlohmann_json::nlohmann_json pendant::warnings)

set(_py ${PENDANT_SYSTEM_PYTHON})
set(_bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set(_out ${CMAKE_CURRENT_BINARY_DIR}/out)

# esc_output's watchdogs (stale estimate, NaN, Inf, latch, re-arm) from the CAN frames.
pendant_add_test(NAME reliability_esc_watchdog
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/esc_watchdog_test.py
          --bin ${_bin} --out ${_out}/esc_watchdog
  LABELS reliability can VCAN SKIPPABLE TIMEOUT 100)
# The light twin of the failover (esc_output + two always-publishing stand-in controllers, in one
# vcan harness): esc_output's own arbitration of two full streams, from the CAN frames.
pendant_add_test(NAME reliability_standby_failover
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/standby_test.py
          --bin ${_bin} --out ${_out}/standby_failover
  LABELS reliability can VCAN SKIPPABLE TIMEOUT 120 ENV PENDANT_DOMAIN=160)

# The whole stack through the launcher, once on a CAN bus (--bus auto: vcan0, else the guest bus;
# skipped where neither exists) and once without a bus (--bus none, every kernel; not in sanitizer
# builds: the closed loop must keep real time).
# pendant_stack_fault_test(<name> <script> <bus> <domain> <timeout s>)
function(pendant_stack_fault_test name script bus domain timeout)
  if(NOT TARGET pendant_stack_recorder OR PENDANT_SANITIZE)
    return()
  endif()
  set(labels reliability integration)
  if(NOT bus STREQUAL "none")
    list(APPEND labels vcan)
  endif()
  pendant_add_test(NAME ${name}
    COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/${script} --bus ${bus}
            --recorder $<TARGET_FILE:pendant_stack_recorder> --bin ${_bin} --out ${_out}/${name}
    LABELS ${labels} TIMEOUT ${timeout} ENV PENDANT_DOMAIN=${domain} SKIPPABLE REALTIME)
endfunction()
# Hot-standby failover: SIGKILL the active controller mid-run (closed loop, pt/LQR).
pendant_stack_fault_test(reliability_controller_failover failover_test.py auto 157 180)
pendant_stack_fault_test(reliability_controller_failover_dds failover_test.py none 158 160)
# Process faults: SIGKILL each service in turn under the launcher's supervisor (`pendant up`).
pendant_stack_fault_test(reliability_process_faults process_faults_test.py auto 162 240)
pendant_stack_fault_test(reliability_process_faults_dds process_faults_test.py none 159 200)

# Bad input at the process boundary, native (DDS on loopback, no CAN): bad YAML files make every
# service exit 2 naming file, field and value before it is active; an unknown controller from
# pendantctl is refused and the running law stays; bad sensor samples are refused and counted.
pendant_add_test(NAME reliability_bad_config
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.py config
          --bin ${_bin} --out ${_out}/bad_config --domain 153
  LABELS reliability TIMEOUT 60)
pendant_add_test(NAME reliability_unknown_controller
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.py controller
          --bin ${_bin} --out ${_out}/unknown_controller --domain 154
  LABELS reliability dds TIMEOUT 90 REALTIME)
pendant_add_test(NAME reliability_bad_sensors
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.py sensors
          --bin ${_bin} --out ${_out}/bad_sensors --domain 156
  LABELS reliability dds TIMEOUT 90 REALTIME)
