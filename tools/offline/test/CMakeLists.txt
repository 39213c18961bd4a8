pendant_add_gtest(NAME offline_simulation_test SOURCES simulation_test.cpp
  LINK pendant::offline LABELS unit TIMEOUT 60)

# The executable end to end: every platform/controller pair for a short run, the summary's keys
# and invariants, the paper's initial condition settling for lqr, and argument/config errors.
pendant_add_test(NAME offline_cli_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_offline.py $<TARGET_FILE:pendant-offline>
          ${CMAKE_CURRENT_BINARY_DIR}/offline_cli_out
  LABELS integration TIMEOUT 120)

# Delay on the nonlinear loop: the delay_robust presets at 10 and 20 ms (and with the 30 ms rotor
# lag) within 1.5 x their delay-free settling time; PD+'s second mode decaying within 5 s on pt/ma.
pendant_add_test(NAME offline_delay_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_delay.py $<TARGET_FILE:pendant-offline>
          ${CMAKE_CURRENT_BINARY_DIR}/offline_delay_out
  LABELS integration TIMEOUT 240)
