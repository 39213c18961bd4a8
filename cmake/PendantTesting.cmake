# Test helpers. Every test carries labels so one kind runs alone: `ctest -L unit`.
# Labels in use: unit, dds, can, integration, reliability, fuzz, install; every VCAN test also gets
# `vcan` (it may run inside user-mode-linux, where sanitizer runtimes do not work: `-LE vcan`).
set(PENDANT_VCAN_HARNESS ${CMAKE_SOURCE_DIR}/deploy/with-vcan CACHE INTERNAL "")
# Tests that need a core to themselves to keep real time hold this ctest resource lock, so `ctest -j`
# never runs two of them at once: the whole-stack runs (tests/integration) and every VCAN test (on a
# kernel without CAN each is a user-mode-linux guest that keeps one host core busy). Seen on the 2-core
# VM: a stack run beside a guest missed discovery for 15 s or damped 0.5 s late.
set(PENDANT_REALTIME_LOCK pendant_realtime_cpu CACHE INTERNAL "")

# pendant_add_gtest(NAME name SOURCES a.cpp ... LINK lib... LABELS l... [TIMEOUT s] [VCAN] [ARGS ...])
# Builds a GoogleTest binary and registers it as one ctest test. VCAN runs it through
# deploy/with-vcan, which uses the host's vcan0 when the kernel has CAN and user-mode-linux otherwise,
# so no SocketCAN test is ever skipped.
function(pendant_add_gtest)
  cmake_parse_arguments(T "VCAN" "NAME;TIMEOUT" "SOURCES;LINK;LABELS;ARGS" ${ARGN})
  if(NOT PENDANT_BUILD_TESTS)
    return()
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LINK} GTest::gtest GTest::gtest_main pendant::warnings)
  set(cmd $<TARGET_FILE:${T_NAME}> ${T_ARGS})
  if(T_VCAN)
    set(cmd ${PENDANT_VCAN_HARNESS} -- ${cmd})
    list(APPEND T_LABELS vcan)
  endif()
  add_test(NAME ${T_NAME} COMMAND ${cmd})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
  if(T_VCAN)
    set_tests_properties(${T_NAME} PROPERTIES RESOURCE_LOCK ${PENDANT_REALTIME_LOCK})
  endif()
endfunction()

# pendant_add_test(NAME name COMMAND cmd... LABELS l... [TIMEOUT s] [VCAN])
# Registers a command (script, process pair, ...) as a ctest test with labels. Tests labelled `fuzz`
# are registered even with PENDANT_BUILD_TESTS=OFF: the `fuzz` preset builds only the fuzz targets.
function(pendant_add_test)
  cmake_parse_arguments(T "VCAN" "NAME;TIMEOUT" "COMMAND;LABELS" ${ARGN})
  if(NOT PENDANT_BUILD_TESTS AND NOT "fuzz" IN_LIST T_LABELS)
    return()
  endif()
  set(cmd ${T_COMMAND})
  if(T_VCAN)
    set(cmd ${PENDANT_VCAN_HARNESS} -- ${cmd})
    list(APPEND T_LABELS vcan)
  endif()
  add_test(NAME ${T_NAME} COMMAND ${cmd})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
  if(T_VCAN)
    set_tests_properties(${T_NAME} PROPERTIES RESOURCE_LOCK ${PENDANT_REALTIME_LOCK})
  endif()
endfunction()
