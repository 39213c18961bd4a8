# Test helpers. Every test carries labels so one kind runs alone: `ctest -L unit`.
# Labels in use: unit, dds, can, integration, reliability, fuzz, install; every VCAN test also gets
# `vcan` (it may run inside the guest bus's virtual machine, where sanitizer runtimes do not work:
# `-LE vcan`).
set(PENDANT_VCAN_HARNESS ${CMAKE_SOURCE_DIR}/launch/with-bus CACHE INTERNAL "")
# Tests that judge real time run alone (RUN_SERIAL): `ctest -j` runs nothing beside them, neither
# another such run nor a CPU-bound unit or offline test. They are the whole-stack runs and every
# VCAN test (on a kernel without CAN each is a guest that keeps one host core busy). Seen on the
# 2-core VM: a stack run beside a guest missed discovery for 15 s or damped 0.5 s late; one beside
# the latency smoke run or a second stack, its command watchdog fired. Use as
# `set_tests_properties(t PROPERTIES ${PENDANT_REALTIME_PROPERTIES})` or the REALTIME option below.
set(PENDANT_REALTIME_PROPERTIES RUN_SERIAL TRUE CACHE INTERNAL "")
# The interpreter of the Python tests and the launcher: Debian's, not a PATH shim (pyenv & co.): the
# launcher needs Debian's PyYAML and matplotlib, and a shim's extra processes cost seconds per start.
find_program(PENDANT_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin /bin NO_DEFAULT_PATH)
if(NOT PENDANT_SYSTEM_PYTHON)
  find_program(PENDANT_SYSTEM_PYTHON NAMES python3 REQUIRED)
endif()

# _pendant_register(cmd...): what both functions below share. VCAN runs cmd through
# launch/with-bus (the host's vcan0 where the kernel has CAN, a guest's otherwise), adds the `vcan`
# label and REALTIME; REALTIME alone runs the test alone; ENV sets the environment; SKIPPABLE
# makes exit status 77 a skip (a test that prints why: a missing bus, a host too slow to judge).
# A function, not a macro: a macro would substitute the command's text again and break an escaped
# shell ${VAR} in it (the fuzz tests' \${PENDANT_FUZZ_SECONDS:-60}).
function(_pendant_register)
  set(cmd ${ARGN})
  if(T_VCAN)
    set(cmd ${PENDANT_VCAN_HARNESS} -- ${cmd})
    list(APPEND T_LABELS vcan)
    set(T_REALTIME ON)
  endif()
  add_test(NAME ${T_NAME} COMMAND ${cmd})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
  if(T_REALTIME)
    set_tests_properties(${T_NAME} PROPERTIES ${PENDANT_REALTIME_PROPERTIES})
  endif()
  if(T_ENV)
    set_tests_properties(${T_NAME} PROPERTIES ENVIRONMENT "${T_ENV}")
  endif()
  if(T_SKIPPABLE)
    set_tests_properties(${T_NAME} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endfunction()

set(_pendant_test_options "VCAN;REALTIME;SKIPPABLE")
set(_pendant_test_values "NAME;TIMEOUT")

# pendant_add_gtest(NAME name SOURCES a.cpp ... LINK lib... LABELS l... [TIMEOUT s] [VCAN]
#                   [REALTIME] [SKIPPABLE] [ENV VAR=value...] [ARGS ...])
# Builds a GoogleTest binary and registers it as one ctest test.
function(pendant_add_gtest)
  cmake_parse_arguments(T "${_pendant_test_options}" "${_pendant_test_values}"
                        "SOURCES;LINK;LABELS;ARGS;ENV" ${ARGN})
  if(NOT PENDANT_BUILD_TESTS)
    return()
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LINK} GTest::gtest GTest::gtest_main pendant::warnings)
  _pendant_register($<TARGET_FILE:${T_NAME}> ${T_ARGS})
endfunction()

# pendant_add_test(NAME name COMMAND cmd... LABELS l... [TIMEOUT s] [VCAN] [REALTIME] [SKIPPABLE]
#                  [ENV VAR=value...])
# Registers a command (script, process pair, ...) as a ctest test with labels. Tests labelled `fuzz`
# are registered even with PENDANT_BUILD_TESTS=OFF: the `fuzz` preset builds only the fuzz targets.
function(pendant_add_test)
  cmake_parse_arguments(T "${_pendant_test_options}" "${_pendant_test_values}"
                        "COMMAND;LABELS;ENV" ${ARGN})
  if(NOT PENDANT_BUILD_TESTS AND NOT "fuzz" IN_LIST T_LABELS)
    return()
  endif()
  _pendant_register(${T_COMMAND})
endfunction()
