# Closed-loop stack tests (label `integration`), issue 6 section 5. Each test is one short
# `deploy/stack run` of the whole stack (imu_ingest, estimator, controller, esc_output, plant_sim)
# inside its own deploy/with-vcan guest (own network and vcan0, so ctest -j is safe), driven and
# judged by stack_test.py. The bounds and how they were derived: README.md.
# Not in sanitizer builds: the closed loop runs in real time at 500 Hz and its bounds (settling,
# staleness) assume release-speed processes; ASan's 2-3x slowdown would test the machine, not the code.
if(NOT PENDANT_BUILD_TESTS OR PENDANT_SANITIZE)
  return()
endif()

# Passive DDS listener: wrench commands, estimates (+ what each law asks there), arm commands.
add_executable(pendant_stack_recorder stack_recorder.cpp)
target_link_libraries(pendant_stack_recorder PRIVATE pendant::dds pendant::control
  pendant::control_config pendant::model_config pendant::config CLI11::CLI11 pendant::warnings)

# The system interpreter, not a PATH shim (pyenv & co.): inside user-mode-linux every fork and page
# fault is expensive, and a shim's extra processes cost seconds per start.
find_program(PENDANT_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin /bin NO_DEFAULT_PATH)
if(NOT PENDANT_SYSTEM_PYTHON)
  find_program(PENDANT_SYSTEM_PYTHON NAMES python3 REQUIRED)
endif()
set(_driver ${CMAKE_CURRENT_SOURCE_DIR}/stack_test.py)
set(_bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set(_out ${CMAKE_CURRENT_BINARY_DIR}/out)

# Settling bounds (s after arming, every |q_i| < 0.01 rad from then on): the offline simulator's
# settling time with the EKF in the loop, plus 2 s for the stack (README.md, "Bounds").
set(_settle_pt_lqr 6.0)
set(_settle_ma_lqr 6.0)

# Whole-stack runs need about two CPUs' worth of user-mode-linux (every syscall traps there; measured
# in README.md, "CPU"), which this project's 2-core development VM cannot give one guest. So:
#  - the closed-loop runs (damping, vendors, start order, swap) use `--can auto`: through vcan0 where
#    the kernel has CAN, natively DDS-only otherwise (plant_sim takes esc_output's thrust reports);
#  - the safety run (watchdog and disarm timed from CAN frames) needs the bus: it is registered where
#    the kernel has vcan, or with -DPENDANT_UML_STACK_TESTS=ON to try it inside user-mode-linux.
#    The CAN-frame timing of esc_output's watchdogs runs everywhere in tests/reliability
#    (esc_output alone in the guest).
execute_process(COMMAND ${CMAKE_SOURCE_DIR}/deploy/with-vcan --mode OUTPUT_VARIABLE _can_mode
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
option(PENDANT_UML_STACK_TESTS "Register the whole-stack CAN tests inside user-mode-linux" OFF)
set(_domain 170)

# pendant_stack_test(<name> <scenario> args...): one stack run on its own DDS domain; stack runs and
# user-mode-linux guests are serialised (PENDANT_REALTIME_LOCK) so each has the CPU its 500 Hz loop
# needs; ctest -j runs the other tests beside.
function(pendant_stack_test name scenario)
  math(EXPR _domain "${_domain} + 1")
  set(_domain ${_domain} PARENT_SCOPE)
  pendant_add_test(NAME ${name}
    COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} ${scenario} --root ${CMAKE_SOURCE_DIR} --bin ${_bin}
            --recorder $<TARGET_FILE:pendant_stack_recorder> --out ${_out}/${name} --can auto ${ARGN}
    LABELS integration TIMEOUT 180)
  if(TEST ${name})
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "PENDANT_DOMAIN=${_domain}"
      RESOURCE_LOCK ${PENDANT_REALTIME_LOCK})
  endif()
endfunction()

pendant_stack_test(stack_damping_pt_lqr_cyclonedds damping --platform pt --controller lqr
  --dds cyclonedds --duration 12 --settle-bound ${_settle_pt_lqr})
pendant_stack_test(stack_damping_ma_lqr_cyclonedds damping --platform ma --controller lqr
  --dds cyclonedds --duration 12 --settle-bound ${_settle_ma_lqr})
pendant_stack_test(stack_damping_pt_lqr_fastdds damping --platform pt --controller lqr
  --dds fastdds --duration 12 --settle-bound ${_settle_pt_lqr})
# Mixed vendors (estimator and esc_output on Fast DDS, the rest on Cyclone DDS), and the start
# order: plant_sim first, then the services upstream to downstream, 1 s apart (the default order of
# the other runs is the reverse: esc_output first, plant_sim last, no delay). The loop must close
# once all are up and damp within the same bound.
pendant_stack_test(stack_damping_pt_lqr_mixed_start_order damping --platform pt --controller lqr
  --dds mixed --duration 12 --settle-bound ${_settle_pt_lqr}
  --start-order plant_sim,imu_ingest,estimator,controller,esc_output --start-delay 1.0)
# LQR -> PD+ in the middle of the transient; the wrench at the swap and the damping after it.
pendant_stack_test(stack_swap_pt_lqr_pdplus swap --platform pt --controller lqr --dds cyclonedds
  --duration 12 --swap-at 1.5 --swap-to pdplus --settle-bound 7.5)

# Watchdog (SIGSTOP of the controller) and disarm, timed from the CAN frames (candump -L). Where the
# kernel has vcan, the whole stack on it; elsewhere esc_output and the bus in a user-mode-linux guest
# linked to the rest over a TAP device (deploy/stack --esc-in-uml; needs root and /dev/net/tun,
# skipped otherwise). -DPENDANT_UML_STACK_TESTS=ON tries the whole stack inside one guest instead.
# In the guest the pass/fail bound adds the same scheduling allowance as tests/reliability (its one
# CPU is at times not run for tens of ms on this 2-core VM); the figures are judged strictly too.
set(PENDANT_UML_SLACK_MS 40 CACHE STRING "Scheduling allowance (ms) of CAN-timed bounds in user-mode-linux")
set(_safety_args safety --root ${CMAKE_SOURCE_DIR} --bin ${_bin}
    --recorder $<TARGET_FILE:pendant_stack_recorder> --out ${_out}/stack_watchdog_disarm_pt
    --platform pt --controller lqr --dds cyclonedds --duration 5 --stop-at 1.5
    --cont-at 1.75 --disarm-at 3.5 --zero-bound-ms 20)
math(EXPR _domain "${_domain} + 1")
if(_can_mode STREQUAL "native-vcan" OR PENDANT_UML_STACK_TESTS)
  pendant_add_test(NAME stack_watchdog_disarm_pt
    COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} ${_safety_args}
    LABELS integration TIMEOUT 180 VCAN)
  set(_safety_env "PENDANT_DOMAIN=${_domain};PENDANT_VCAN_TIMEOUT=170;PENDANT_UML_MEM=1024M")
else()
  pendant_add_test(NAME stack_watchdog_disarm_pt
    COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} ${_safety_args} --can uml-esc
            --slack-ms ${PENDANT_UML_SLACK_MS}
    LABELS integration vcan TIMEOUT 180)
  set(_safety_env "PENDANT_DOMAIN=${_domain}")
endif()
if(TEST stack_watchdog_disarm_pt)
  set_tests_properties(stack_watchdog_disarm_pt PROPERTIES
    ENVIRONMENT "${_safety_env}" SKIP_RETURN_CODE 77
    RESOURCE_LOCK ${PENDANT_REALTIME_LOCK})
endif()
# The driver's CAN timing analysis on a synthetic capture with known answers (native, about 1 s):
# a 17 ms watchdog and 9 ms disarm must be measured as such and pass, 23 ms must fail.
pendant_add_test(NAME stack_test_selfcheck
  COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} selfcheck --root ${CMAKE_SOURCE_DIR} --bin ${_bin}
          --out ${_out}/stack_test_selfcheck
  LABELS unit TIMEOUT 60)
