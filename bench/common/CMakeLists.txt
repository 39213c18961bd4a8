# What every C++ benchmark reports beside its figures (percentiles, the machine): one header.
add_library(pendant_bench_report INTERFACE)
add_library(pendant::bench_report ALIAS pendant_bench_report)
target_include_directories(pendant_bench_report INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pendant_bench_report INTERFACE pendant::metrics nlohmann_json::nlohmann_json)
