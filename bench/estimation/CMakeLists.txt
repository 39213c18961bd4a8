# EKF cost per 500 Hz step (measurement updates due in the period + predict): median, p99, JSON.
if(NOT PENDANT_BUILD_BENCHMARKS)
  return()
endif()
add_executable(pendant-bench-ekf bench_ekf.cpp)
target_link_libraries(pendant-bench-ekf PRIVATE pendant::estimation pendant::sensors
  nlohmann_json::nlohmann_json CLI11::CLI11 pendant::bench_report pendant::warnings)
