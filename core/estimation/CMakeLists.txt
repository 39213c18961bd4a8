# pendant::estimation: the continuous-discrete EKF with intermittent multi-rate measurements (pure).
add_library(pendant_estimation src/ekf.cpp src/estimator_core.cpp)
add_library(pendant::estimation ALIAS pendant_estimation)
target_include_directories(pendant_estimation PUBLIC include)
target_link_libraries(pendant_estimation PUBLIC pendant::model PRIVATE pendant::sensors
                      pendant::warnings)

# YAML loader for EkfParams (separate so the filter itself stays free of file I/O).
add_library(pendant_estimation_config config/ekf_config.cpp)
add_library(pendant::estimation_config ALIAS pendant_estimation_config)
target_include_directories(pendant_estimation_config PUBLIC config/include)
target_link_libraries(pendant_estimation_config PUBLIC pendant::estimation pendant::config
                      PRIVATE pendant::warnings)

# EstimatorCore <-> the messages, shared by services/estimator and tools/replay (header only).
add_library(pendant_estimation_wire INTERFACE)
add_library(pendant::estimation_wire ALIAS pendant_estimation_wire)
target_include_directories(pendant_estimation_wire INTERFACE wire/include)
target_link_libraries(pendant_estimation_wire INTERFACE pendant::estimation pendant::msg)

pendant_add_gtest(NAME ekf_test SOURCES test/ekf_test.cpp
                  LINK pendant::estimation pendant::sensors pendant::allocation_guard
                  LABELS unit TIMEOUT 120)
pendant_add_gtest(NAME estimator_core_test SOURCES test/estimator_core_test.cpp
                  LINK pendant::estimation pendant::allocation_guard LABELS unit TIMEOUT 60)
pendant_add_gtest(NAME ekf_config_test SOURCES test/ekf_config_test.cpp
                  LINK pendant::estimation_config LABELS unit TIMEOUT 30)

# The EKF fed by the sensor simulator, for simulated closed loops (pendant-offline, tests).
add_library(pendant_estimation_sim sim/simulated_estimator.cpp)
add_library(pendant::estimation_sim ALIAS pendant_estimation_sim)
target_include_directories(pendant_estimation_sim PUBLIC sim/include)
target_link_libraries(pendant_estimation_sim PUBLIC pendant::estimation pendant::sensors
                      PRIVATE pendant::warnings)

pendant_add_gtest(NAME simulated_estimator_test SOURCES test/simulated_estimator_test.cpp
                  LINK pendant::estimation_sim pendant::allocation_guard LABELS unit TIMEOUT 60)
