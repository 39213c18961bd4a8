# Closed loop with a simulated PX4 on uXRCE-DDS (issue 18): tests/px4/px4_loop_test.py runs one
# timed run of the launcher with --fc px4 (plant_sim --fc px4, imu_ingest --fc px4, esc_output
# --output px4, no CAN bus) and checks damping against 1.5 x pendant-offline's settling time, the
# offboard heartbeat and PX4's clock handling. Not in sanitizer builds (real time at 500 Hz, like
# tests/integration). Runs serialised with the other real-time runs (PENDANT_REALTIME_PROPERTIES: alone).
if(NOT PENDANT_BUILD_TESTS OR PENDANT_SANITIZE)
  return()
endif()
find_program(PENDANT_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin /bin NO_DEFAULT_PATH)
set(_driver ${CMAKE_CURRENT_SOURCE_DIR}/px4_loop_test.py)
set(_domain 200)

function(pendant_px4_loop_test name)
  math(EXPR _domain "${_domain} + 1")
  set(_domain ${_domain} PARENT_SCOPE)
  pendant_add_test(NAME ${name}
    COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} --root ${CMAKE_SOURCE_DIR}
            --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --out ${CMAKE_CURRENT_BINARY_DIR}/out/${name}
            --platform pt --controller lqr --duration 10 ${ARGN}
    LABELS integration TIMEOUT 150)
  if(TEST ${name})
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "PENDANT_DOMAIN=${_domain}"
      ${PENDANT_REALTIME_PROPERTIES} SKIP_RETURN_CODE 77)
  endif()
endfunction()

# PX4's clock 3.2 s ahead of the system clock and 300 ppm fast: the offset estimator absorbs both.
set(_clock --px4-clock-offset-s 3.2 --px4-clock-drift-ppm 300)
pendant_px4_loop_test(px4_loop_cyclonedds --dds cyclonedds --fc-dds cyclonedds ${_clock})
pendant_px4_loop_test(px4_loop_fastdds --dds fastdds --fc-dds fastdds ${_clock})
# Mixed: the stack on Cyclone DDS, PX4's side on Fast DDS (as with the Micro XRCE-DDS Agent). PX4's
# clock jumps back 0.5 s at 3 s and forward 0.8 s at 6 s of the run: two jumps counted, the samples
# mapped across them refused, the loop still damps.
pendant_px4_loop_test(px4_loop_mixed_clock_jumps --dds cyclonedds --fc-dds fastdds
  --px4-clock-steps 3,-0.5 6,0.8 --expect-jumps 2)

# Bad PX4 input over DDS against a real imu_ingest --fc px4 (about 6 s): NaN and non-unit
# quaternions, a stale and a repeated sample, PX4's clock stepping back and forward, reset counter
# changes; judged from imu_ingest's own health counters.
add_executable(px4_bad_input_test px4_bad_input_test.cpp)
target_link_libraries(px4_bad_input_test PRIVATE pendant::dds pendant::service CLI11::CLI11
                      pendant::warnings)
math(EXPR _domain "${_domain} + 1")
pendant_add_test(NAME px4_bad_input
  COMMAND $<TARGET_FILE:px4_bad_input_test> --imu-ingest $<TARGET_FILE:imu_ingest>
          --config ${CMAKE_SOURCE_DIR}/deploy/config/pendant.yaml
  LABELS integration dds TIMEOUT 90)
set_tests_properties(px4_bad_input PROPERTIES ENVIRONMENT "PENDANT_DOMAIN=${_domain}"
  SKIP_RETURN_CODE 77)
