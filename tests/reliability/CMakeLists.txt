# tests/reliability: faults and bad input at process level (label `reliability`). The CAN ones run
# through deploy/with-vcan (VCAN) and assert from candump -L logs of the bus.
add_executable(pendant_fault_injector fault_injector.cpp)
target_link_libraries(pendant_fault_injector PRIVATE pendant::dds CLI11::CLI11 pendant::warnings)

find_program(PENDANT_TEST_PYTHON NAMES python3 REQUIRED)
set(_bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set(_out ${CMAKE_CURRENT_BINARY_DIR}/out)

# esc_output's watchdogs (stale estimate, NaN, Inf, latch, re-arm) from the CAN frames.
pendant_add_test(NAME reliability_esc_watchdog
  COMMAND ${PENDANT_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/esc_watchdog_test.py
          --bin ${_bin} --out ${_out}/esc_watchdog
  LABELS reliability can VCAN TIMEOUT 100)
