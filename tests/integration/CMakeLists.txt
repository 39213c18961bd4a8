# Closed-loop stack tests (label `integration`), issue 6 section 5. Each test is one short timed run
# of the whole stack (imu_ingest, estimator, controller, esc_output, plant_sim) through the launcher
# (launch/pendant_launch) on its own DDS domain, with --bus auto: vcan0 where the kernel has CAN,
# else the guest bus (root and /dev/net/tun), else DDS only; driven and judged by stack_test.py.
# The bounds and how they were derived: README.md.
if(NOT PENDANT_BUILD_TESTS OR PENDANT_SANITIZE)
  return()
endif()

# Passive DDS listener: wrench commands, estimates (+ what each law asks there), arm commands.
add_executable(pendant_stack_recorder stack_recorder.cpp)
target_link_libraries(pendant_stack_recorder PRIVATE pendant::dds pendant::control
  pendant::control_config pendant::model_config pendant::config CLI11::CLI11 pendant::warnings)

set(_driver ${CMAKE_CURRENT_SOURCE_DIR}/stack_test.py)
set(_bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set(_out ${CMAKE_CURRENT_BINARY_DIR}/out)

# Settling bounds (s after arming, every |q_i| < 0.01 rad from then on): 1.5 x the offline
# simulator's settling time with the EKF and the ESCs' rotor lag in the loop, rounded up to 0.5 s
# (README.md, "Bounds").
set(_settle_pt_lqr 2.0)
set(_settle_ma_lqr 2.0)
set(_settle_pt_swap 2.0)
# The mixed-vendor start-order run arms once every process reports active, but Cyclone DDS and
# Fast DDS participants may still be matching their endpoints then (discovery
# across the vendors takes seconds under load); the loop closes when the last hop has matched. Its
# bound adds 4 s for that to the damping bound (seen with Cyclone's default 30 s SPDP interval:
# the loop closed 2.7-5 s after the arm; with deploy/dds/cyclonedds.xml's 1 s, at the arm).
set(_settle_pt_mixed_start 6.0)

set(_domain 170)

# pendant_stack_test(<name> <scenario> args...): one stack run on its own DDS domain; stack runs and
# VCAN tests are serialised (REALTIME) so each has the CPU its 500 Hz loop needs; ctest -j runs the
# other tests beside.
function(pendant_stack_test name scenario)
  math(EXPR _domain "${_domain} + 1")
  set(_domain ${_domain} PARENT_SCOPE)
  pendant_add_test(NAME ${name}
    COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} ${scenario} --bin ${_bin}
            --recorder $<TARGET_FILE:pendant_stack_recorder> --out ${_out}/${name} --bus auto ${ARGN}
    LABELS integration vcan TIMEOUT 180 ENV PENDANT_DOMAIN=${_domain} SKIPPABLE REALTIME)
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
  --dds mixed --duration 12 --settle-bound ${_settle_pt_mixed_start}
  --start-order plant_sim,imu_ingest,estimator,controller,esc_output --start-delay 1.0)
# LQR -> PD+ in the middle of the transient; the wrench at the swap and the damping after it.
pendant_stack_test(stack_swap_pt_lqr_pdplus swap --platform pt --controller lqr --dds cyclonedds
  --duration 12 --swap-at 1.5 --swap-to pdplus --settle-bound ${_settle_pt_swap})

# The composed form (services/composed): the four services as threads of one pendant-composed
# process, DDS only (--bus none: no CAN needed, so no `vcan` label; plant_sim applies esc_output's
# thrust reports), damped within the same bound as the separate processes' runs above; one run
# per vendor (the four share one in this form).
foreach(_vendor cyclonedds fastdds)
  math(EXPR _domain "${_domain} + 1")
  pendant_add_test(NAME stack_damping_pt_lqr_composed_${_vendor}
    COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} damping --bin ${_bin}
            --recorder $<TARGET_FILE:pendant_stack_recorder>
            --out ${_out}/stack_damping_pt_lqr_composed_${_vendor} --bus none --composed
            --platform pt --controller lqr --dds ${_vendor} --duration 12
            --settle-bound ${_settle_pt_lqr}
    LABELS integration TIMEOUT 180 ENV PENDANT_DOMAIN=${_domain} SKIPPABLE REALTIME)
endforeach()
# ... and chained (--chain: each stage also runs on the thread of the one before it, service_node.hpp),
# on Cyclone DDS, the vendor the chain is the lower-latency form for (docs/results.md).
math(EXPR _domain "${_domain} + 1")
pendant_add_test(NAME stack_damping_pt_lqr_composed_chain_cyclonedds
  COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} damping --bin ${_bin}
          --recorder $<TARGET_FILE:pendant_stack_recorder>
          --out ${_out}/stack_damping_pt_lqr_composed_chain_cyclonedds --bus none --composed --chain
          --platform pt --controller lqr --dds cyclonedds --duration 12
          --settle-bound ${_settle_pt_lqr}
  LABELS integration TIMEOUT 180 ENV PENDANT_DOMAIN=${_domain} SKIPPABLE REALTIME)

# Watchdog (SIGSTOP of the controller) and disarm, timed from the CAN frames (candump -L): zero
# within 20 ms, strictly where the bus is native; on the guest bus plus its scheduling allowance,
# printed beside each figure. Skipped (77) where --bus auto gives no CAN bus.
pendant_stack_test(stack_watchdog_disarm_pt safety --platform pt --controller lqr --dds cyclonedds
  --duration 5 --stop-at 1.5 --cont-at 1.75 --disarm-at 3.5 --zero-bound-ms 20)
# The driver's CAN timing analysis on a synthetic capture with known answers (native, about 1 s):
# a 17 ms watchdog and 9 ms disarm must be measured as such and pass, 23 ms must fail.
pendant_add_test(NAME stack_test_selfcheck
  COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} selfcheck --bin ${_bin}
          --out ${_out}/stack_test_selfcheck
  LABELS unit TIMEOUT 60)

# The vehicle's real-time profile (`up --realtime`): every thread of the four services SCHED_FIFO
# at its configured priority, memory locked, on both vendors (about 15 s; exit 77 without
# CAP_SYS_NICE).
pendant_add_test(NAME stack_realtime_threads
  COMMAND ${PENDANT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/realtime_threads_test.py --bin ${_bin}
          --out ${_out}/stack_realtime_threads
  LABELS integration dds TIMEOUT 120 ENV PENDANT_DOMAIN=189 SKIPPABLE REALTIME)
