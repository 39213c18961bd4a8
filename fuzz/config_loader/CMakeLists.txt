# Configuration-loader fuzz target (fuzz_config.cpp). With -DPENDANT_FUZZ=ON (clang, the `fuzz`
# preset) it is a libFuzzer binary run for PENDANT_FUZZ_SECONDS over a copy of the seed corpus;
# otherwise the same source builds as a corpus-replay executable. Both are ctest tests labelled
# `fuzz`.
# The environment's PENDANT_FUZZ_SECONDS at test time overrides the cache value (CI sets it).
set(PENDANT_FUZZ_SECONDS 60 CACHE STRING "libFuzzer -max_total_time for the fuzz tests, s")
set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(_libs pendant::config pendant::model_config pendant::control_config
  pendant::estimation_config pendant::sensors_config pendant::ingest_config
  pendant::actuation_config pendant::rt pendant::warnings)

if(PENDANT_FUZZ)
  add_executable(fuzz_config_loader fuzz_config.cpp)
  target_compile_options(fuzz_config_loader PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_config_loader PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_config_loader PRIVATE ${_libs})
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/corpus-work)
  # -max_len keeps inputs config-sized (a few KiB); deeper inputs only test yaml-cpp's recursion.
  pendant_add_test(NAME fuzz_config_loader
    COMMAND sh -c "rm -rf '${_work}' && cp -r '${_corpus}' '${_work}' && exec \"$0\" -max_total_time=\${PENDANT_FUZZ_SECONDS:-${PENDANT_FUZZ_SECONDS}} -timeout=10 -max_len=4096 '${_work}'"
            $<TARGET_FILE:fuzz_config_loader>
    LABELS fuzz TIMEOUT 900)
else()
  add_executable(fuzz_config_loader_replay fuzz_config.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/../dronecan_decoder/replay_main.cpp)
  target_link_libraries(fuzz_config_loader_replay PRIVATE ${_libs})
  pendant_add_test(NAME fuzz_config_loader_replay
    COMMAND $<TARGET_FILE:fuzz_config_loader_replay> ${_corpus} LABELS fuzz TIMEOUT 60)
endif()
