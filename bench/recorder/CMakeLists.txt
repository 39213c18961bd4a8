# bench/recorder: what pendant-record costs the loop, and its MB per minute (run_recorder_bench.py).
if(NOT PENDANT_BUILD_BENCHMARKS)
  return()
endif()
add_executable(pendant_recorder_latency loop_latency.cpp)
target_link_libraries(pendant_recorder_latency PRIVATE pendant::replay pendant::metrics nlohmann_json::nlohmann_json
                      pendant::warnings)
