# launch/: the launcher (pendant_launch, launch/README.md) and its tests.
set(_py ${PENDANT_SYSTEM_PYTHON})
pendant_add_test(NAME launch_stack_test
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_launch.py LABELS unit TIMEOUT 60)
pendant_add_test(NAME launch_analysis_test
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_analysis.py LABELS unit TIMEOUT 60)
pendant_add_test(NAME launch_guest_collect_test
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/pendant_launch/bus/guest/test_collect.py
  LABELS unit TIMEOUT 60)
# The one latency run in ctest: 3 s without a bus natively (about 15 s wall), through the launcher;
# the whole stack, so it runs alone (REALTIME).
pendant_add_test(NAME launch_latency_smoke_test
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/tests/latency_smoke_test.py
          ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/out/latency_smoke
  LABELS dds integration TIMEOUT 90 REALTIME ENV PENDANT_DOMAIN=169)
