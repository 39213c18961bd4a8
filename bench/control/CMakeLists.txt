# Controller step cost (LQR, PD+) for od / pt / ma: median and percentiles, JSON output.
if(NOT PENDANT_BUILD_BENCHMARKS)
  return()
endif()
add_executable(pendant-bench-control bench_control.cpp)
target_link_libraries(pendant-bench-control PRIVATE pendant::control nlohmann_json::nlohmann_json
  CLI11::CLI11 pendant::bench_report pendant::warnings)
