# CAN tests on vcan0 (label `can`): every one runs through launch/with-bus (VCAN), natively where
# the kernel has CAN and in the guest bus's virtual machine otherwise, so none is ever skipped.
add_executable(pendant_esc_host esc_host.cpp)
target_link_libraries(pendant_esc_host PRIVATE pendant::esc_sim pendant::socketcan CLI11::CLI11
  nlohmann_json::nlohmann_json pendant::warnings)

if(PENDANT_BUILD_TESTS)
  add_library(pendant_can_test_support STATIC support/bus_fixture.cpp)
  target_include_directories(pendant_can_test_support PUBLIC support)
  target_link_libraries(pendant_can_test_support PUBLIC pendant::esc_sim pendant::socketcan
    Threads::Threads PRIVATE pendant::warnings)
endif()

pendant_add_gtest(NAME can_esc_test SOURCES can_esc_test.cpp
  LINK pendant_can_test_support nlohmann_json::nlohmann_json LABELS can VCAN TIMEOUT 90)
if(TARGET can_esc_test)
  target_compile_definitions(can_esc_test PRIVATE PENDANT_ESC_HOST="$<TARGET_FILE:pendant_esc_host>")
  add_dependencies(can_esc_test pendant_esc_host)
endif()

# 500 Hz for 10 s with 4, 6 and 8 ESCs (1, 2 and 3 frames per command): one ctest test each.
pendant_add_gtest(NAME can_no_loss_4esc_test SOURCES can_no_loss_test.cpp
  LINK pendant_can_test_support LABELS can VCAN TIMEOUT 90 ARGS --gtest_filter=*FourEscs*)
pendant_add_test(NAME can_no_loss_6esc_test
  COMMAND $<TARGET_FILE:can_no_loss_4esc_test> --gtest_filter=*SixEscs* LABELS can VCAN TIMEOUT 90)
pendant_add_test(NAME can_no_loss_8esc_test
  COMMAND $<TARGET_FILE:can_no_loss_4esc_test> --gtest_filter=*EightEscs* LABELS can VCAN TIMEOUT 90)

pendant_add_gtest(NAME can_noise_test SOURCES can_noise_test.cpp
  LINK pendant_can_test_support LABELS can VCAN TIMEOUT 90)

# The harness itself: exit status and output pass through, the mode is exported.
pendant_add_test(NAME with_vcan_harness_test
  COMMAND ${CMAKE_SOURCE_DIR}/tests/can/with_vcan_test.sh ${PENDANT_VCAN_HARNESS}
  LABELS can TIMEOUT 90)

# esc_output and the simulated ESC nodes (tools/esc_nodes) on one bus: unfinished transfers (timed
# out, interrupted) injected with cansend are counted in both health reports; esc_output's ESC
# telemetry flags ESCs that stop.
find_program(PENDANT_CAN_TEST_PYTHON NAMES python3 PATHS /usr/bin /bin NO_DEFAULT_PATH)
pendant_add_test(NAME can_unfinished_transfers_test
  COMMAND ${PENDANT_CAN_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/unfinished_transfers_test.py
          --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --out ${CMAKE_CURRENT_BINARY_DIR}/out/unfinished_transfers
  LABELS can VCAN TIMEOUT 120)
if(TEST can_unfinished_transfers_test)
  set_tests_properties(can_unfinished_transfers_test PROPERTIES ENVIRONMENT "PENDANT_DOMAIN=168")
endif()
