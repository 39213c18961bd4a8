# pendant_can_bench: DroneCAN encode cost and vcan send -> receive latency at 500 Hz (JSON).
# Run on vcan: launch/with-bus -- build/<dir>/bin/pendant_can_bench --out can_bench.json
if(PENDANT_BUILD_BENCHMARKS)
  add_executable(pendant_can_bench can_bench.cpp)
  target_link_libraries(pendant_can_bench PRIVATE pendant::dronecan pendant::socketcan pendant::rt
    pendant::bench_report CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads pendant::warnings)
endif()
