# pendant::ingest: validation of flight-controller sensor samples and the FC <-> model frame
# conversion (pure). imu_ingest wires it to DDS.
add_library(pendant_ingest src/sensor_validator.cpp src/px4_clock.cpp src/px4_ingest.cpp)
add_library(pendant::ingest ALIAS pendant_ingest)
target_include_directories(pendant_ingest PUBLIC include)
target_link_libraries(pendant_ingest PUBLIC Eigen3::Eigen PRIVATE pendant::warnings)

add_library(pendant_ingest_config config/ingest_config.cpp)
add_library(pendant::ingest_config ALIAS pendant_ingest_config)
target_include_directories(pendant_ingest_config PUBLIC config/include)
target_link_libraries(pendant_ingest_config PUBLIC pendant::ingest pendant::config PRIVATE pendant::warnings)

# imu_ingest's sample -> Measurement step, shared by services/imu_ingest and tools/replay (header
# only).
add_library(pendant_ingest_wire INTERFACE)
add_library(pendant::ingest_wire ALIAS pendant_ingest_wire)
target_include_directories(pendant_ingest_wire INTERFACE wire/include)
target_link_libraries(pendant_ingest_wire INTERFACE pendant::ingest pendant::msg)

pendant_add_gtest(NAME px4_ingest_test SOURCES test/px4_clock_test.cpp test/px4_ingest_test.cpp
                  LINK pendant::ingest pendant::ingest_config pendant::allocation_guard LABELS unit)
pendant_add_gtest(NAME ingest_test SOURCES test/sensor_validator_test.cpp test/frames_test.cpp
                  LINK pendant::ingest pendant::ingest_config pendant::allocation_guard LABELS unit)
