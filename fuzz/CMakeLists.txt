# fuzz: every child folder with a CMakeLists.txt is a module; each declares its target with
# pendant_add_fuzz_target() below.
set(PENDANT_FUZZ_SECONDS 60 CACHE STRING "libFuzzer -max_total_time for the fuzz tests, s")

# pendant_add_fuzz_target(NAME n SOURCE file.cpp LIBS lib... [FUZZER_ARGS arg...])
# With -DPENDANT_FUZZ=ON (clang, the `fuzz` preset): the libFuzzer binary `n`, and a ctest test `n`
# fuzzing for PENDANT_FUZZ_SECONDS (the environment's value at test time wins; CI sets it) over a
# copy of the seed corpus in the folder's corpus/. Otherwise: `n_replay`, the same source linked with
# replay_main.cpp, and a test feeding it every corpus file once. Both tests are labelled `fuzz`.
function(pendant_add_fuzz_target)
  cmake_parse_arguments(F "" "NAME;SOURCE" "LIBS;FUZZER_ARGS" ${ARGN})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
  if(PENDANT_FUZZ)
    add_executable(${F_NAME} ${F_SOURCE})
    target_compile_options(${F_NAME} PRIVATE -fsanitize=fuzzer)
    target_link_options(${F_NAME} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${F_NAME} PRIVATE ${F_LIBS} pendant::warnings)
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus-work)  # libFuzzer adds to its corpus: not the tree's
    list(JOIN F_FUZZER_ARGS " " extra)
    pendant_add_test(NAME ${F_NAME}
      COMMAND sh -c "rm -rf '${work}' && cp -r '${corpus}' '${work}' && exec \"$0\" -max_total_time=\${PENDANT_FUZZ_SECONDS:-${PENDANT_FUZZ_SECONDS}} -timeout=10 ${extra} '${work}'"
              $<TARGET_FILE:${F_NAME}>
      LABELS fuzz TIMEOUT 900)
  else()
    add_executable(${F_NAME}_replay ${F_SOURCE} ${PENDANT_FUZZ_REPLAY_MAIN})
    target_link_libraries(${F_NAME}_replay PRIVATE ${F_LIBS} pendant::warnings)
    pendant_add_test(NAME ${F_NAME}_replay
      COMMAND $<TARGET_FILE:${F_NAME}_replay> ${corpus} LABELS fuzz TIMEOUT 60)
  endif()
endfunction()
set(PENDANT_FUZZ_REPLAY_MAIN ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)

pendant_add_children()

# In the fuzz preset, give libFuzzer coverage of the libraries under test, not only of the target's
# own file: instrument them with -fsanitize=fuzzer-no-link (targets are global, so this works from
# here; nothing changes in the other presets).
if(PENDANT_FUZZ)
  foreach(lib pendant_dronecan pendant_config pendant_model_config pendant_control_config
              pendant_estimation_config pendant_sensors_config pendant_ingest_config
              pendant_actuation_config)
    if(TARGET ${lib})
      set_property(TARGET ${lib} APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
    endif()
  endforeach()
endif()
