# DroneCAN decoder fuzz target. With -DPENDANT_FUZZ=ON (clang, the `fuzz` preset) it is a libFuzzer
# binary run for PENDANT_FUZZ_SECONDS over a copy of the seed corpus; otherwise the same source
# builds as a corpus-replay executable. Both are ctest tests labelled `fuzz`.
# The environment's PENDANT_FUZZ_SECONDS at test time overrides the cache value (CI sets it).
set(PENDANT_FUZZ_SECONDS 60 CACHE STRING "libFuzzer -max_total_time for the fuzz tests, s")
set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

if(PENDANT_FUZZ)
  add_executable(fuzz_dronecan_decoder fuzz_decoder.cpp)
  target_compile_options(fuzz_dronecan_decoder PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_dronecan_decoder PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_dronecan_decoder PRIVATE pendant::dronecan pendant::warnings)
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/corpus-work)
  pendant_add_test(NAME fuzz_dronecan_decoder
    COMMAND sh -c "rm -rf '${_work}' && cp -r '${_corpus}' '${_work}' && exec \"$0\" -max_total_time=\${PENDANT_FUZZ_SECONDS:-${PENDANT_FUZZ_SECONDS}} -timeout=10 '${_work}'"
            $<TARGET_FILE:fuzz_dronecan_decoder>
    LABELS fuzz TIMEOUT 900)
else()
  add_executable(fuzz_dronecan_decoder_replay fuzz_decoder.cpp replay_main.cpp)
  target_link_libraries(fuzz_dronecan_decoder_replay PRIVATE pendant::dronecan pendant::warnings)
  pendant_add_test(NAME fuzz_dronecan_decoder_replay
    COMMAND $<TARGET_FILE:fuzz_dronecan_decoder_replay> ${_corpus} LABELS fuzz TIMEOUT 60)
endif()
