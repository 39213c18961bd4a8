# Cost per call of the bounded allocator for od / pt / ma: median and percentiles, JSON output.
if(NOT PENDANT_BUILD_BENCHMARKS)
  return()
endif()
add_executable(pendant-bench-allocation bench_allocation.cpp)
target_link_libraries(pendant-bench-allocation PRIVATE pendant::allocation nlohmann_json::nlohmann_json
  CLI11::CLI11 pendant::bench_report pendant::warnings)
