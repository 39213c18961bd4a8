# tests/dds: inter-process DDS tests. pendant_dds_test_driver is one side of a pair;
# dds_process_test.py starts the pairs. Every test has its own domain id (ctest -j safe).
add_executable(pendant_dds_test_driver dds_test_driver.cpp)
target_link_libraries(pendant_dds_test_driver PRIVATE pendant::dds CLI11::CLI11 pendant::warnings)

find_program(PENDANT_TEST_PYTHON NAMES python3 REQUIRED)
set(_script ${CMAKE_CURRENT_SOURCE_DIR}/dds_process_test.py)
set(_driver $<TARGET_FILE:pendant_dds_test_driver>)
set(_domain 110)  # 100.. for tests/dds; runtime/dds's unit test uses 201..

# pendant_dds_process_test(<name> <scenario> <labels> args...)
function(pendant_dds_process_test name scenario labels)
  pendant_add_test(NAME ${name}
                   COMMAND ${PENDANT_TEST_PYTHON} ${_script} ${scenario} --driver ${_driver}
                           --domain ${_domain} ${ARGN}
                   LABELS ${labels} TIMEOUT 60)
  math(EXPR next "${_domain} + 1")
  set(_domain ${next} PARENT_SCOPE)
endfunction()

set(_short_cyclonedds c)
set(_short_fastdds f)
foreach(w cyclonedds fastdds)
  foreach(r cyclonedds fastdds)
    set(pair ${_short_${w}}${_short_${r}})
    if(NOT w STREQUAL r)
      pendant_dds_process_test(dds_interop_${pair} interop "dds;integration" --writer ${w} --reader ${r})
      pendant_dds_process_test(dds_latejoin_${pair} latejoin dds --writer ${w} --reader ${r})
      pendant_dds_process_test(dds_deadline_${pair} deadline dds --writer ${w} --reader ${r})
    endif()
    pendant_dds_process_test(dds_reliable_${pair} reliable dds --writer ${w} --reader ${r})
  endforeach()
endforeach()
# Exclusive ownership, reader / weak / strong writer: same vendor and mixed.
pendant_dds_process_test(dds_ownership_ccc ownership "dds;reliability" --reader cyclonedds --weak cyclonedds --strong cyclonedds)
pendant_dds_process_test(dds_ownership_fff ownership "dds;reliability" --reader fastdds --weak fastdds --strong fastdds)
pendant_dds_process_test(dds_ownership_cfc ownership "dds;reliability" --reader cyclonedds --weak fastdds --strong cyclonedds)
pendant_dds_process_test(dds_ownership_fcf ownership "dds;reliability" --reader fastdds --weak cyclonedds --strong fastdds)
# Fast DDS with its shared-memory transport as well (PENDANT_FASTDDS_TRANSPORT=shm; the others run on
# the default, UDPv4 only), both directions, and between two Fast DDS processes.
pendant_dds_process_test(dds_interop_cf_shm interop "dds;integration" --writer cyclonedds --reader fastdds)
set_tests_properties(dds_interop_cf_shm PROPERTIES ENVIRONMENT PENDANT_FASTDDS_TRANSPORT=shm)
pendant_dds_process_test(dds_interop_fc_shm interop "dds;integration" --writer fastdds --reader cyclonedds)
set_tests_properties(dds_interop_fc_shm PROPERTIES ENVIRONMENT PENDANT_FASTDDS_TRANSPORT=shm)
pendant_dds_process_test(dds_reliable_ff_shm reliable dds --writer fastdds --reader fastdds)
set_tests_properties(dds_reliable_ff_shm PROPERTIES ENVIRONMENT PENDANT_FASTDDS_TRANSPORT=shm)
