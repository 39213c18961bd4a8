# bench/dds_pingpong: one-hop round trip per vendor pair, side by side with ddsperf (run_pingpong.py).
if(NOT PENDANT_BUILD_BENCHMARKS)
  return()
endif()
add_executable(pendant_dds_pingpong dds_pingpong.cpp)
target_link_libraries(pendant_dds_pingpong PRIVATE pendant::dds CLI11::CLI11
                      nlohmann_json::nlohmann_json pendant::metrics pendant::warnings)

# `cmake --build <build> --target run_dds_pingpong` runs every pairing and ddsperf, writes
# <build>/bench_results/dds_pingpong.json.
find_program(PENDANT_BENCH_PYTHON NAMES python3 REQUIRED)
add_custom_target(run_dds_pingpong
  COMMAND ${PENDANT_BENCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_pingpong.py
          --bin $<TARGET_FILE_DIR:pendant_dds_pingpong>
          --out ${CMAKE_BINARY_DIR}/bench_results/dds_pingpong.json
  DEPENDS pendant_dds_pingpong
  USES_TERMINAL
  COMMENT "DDS ping-pong benchmark (pendant::dds per vendor pair, and ddsperf)")
