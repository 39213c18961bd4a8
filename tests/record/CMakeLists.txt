# The recorder and the replay on a real stack run, read by the official MCAP readers (README.md).
# Not in sanitizer builds, as tests/integration: the stack runs in real time at 500 Hz.
if(NOT PENDANT_BUILD_TESTS OR PENDANT_SANITIZE)
  return()
endif()
find_program(PENDANT_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin /bin NO_DEFAULT_PATH)
set(_driver ${CMAKE_CURRENT_SOURCE_DIR}/record_run.py)
set(_bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set(_out ${CMAKE_CURRENT_BINARY_DIR}/out)
set(_node ${CMAKE_CURRENT_BINARY_DIR}/node)

pendant_add_test(NAME record_node_setup COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/npm_setup.sh ${_node}
                 LABELS record TIMEOUT 300)
pendant_add_test(NAME record_stack_run
                 COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} run --root ${CMAKE_SOURCE_DIR} --bin ${_bin} --out ${_out}
                 LABELS record dds integration TIMEOUT 180)
pendant_add_test(NAME record_official_readers
                 COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} readers --bin ${_bin} --out ${_out} --node-dir ${_node}
                 LABELS record TIMEOUT 120)
pendant_add_test(NAME replay_same_config
                 COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} replay-same --root ${CMAKE_SOURCE_DIR} --bin ${_bin} --out ${_out}
                 LABELS record TIMEOUT 120)
pendant_add_test(NAME replay_changed_config
                 COMMAND ${PENDANT_SYSTEM_PYTHON} ${_driver} replay-changed --root ${CMAKE_SOURCE_DIR} --bin ${_bin} --out ${_out}
                 LABELS record TIMEOUT 120)
if(TEST record_stack_run)
  set_tests_properties(record_node_setup PROPERTIES FIXTURES_SETUP record_node)
  set_tests_properties(record_stack_run PROPERTIES FIXTURES_SETUP record_run ENVIRONMENT "PENDANT_DOMAIN=150"
                       ${PENDANT_REALTIME_PROPERTIES})
  set_tests_properties(record_official_readers PROPERTIES FIXTURES_REQUIRED "record_node;record_run")
  set_tests_properties(replay_same_config replay_changed_config PROPERTIES FIXTURES_REQUIRED record_run)
endif()
