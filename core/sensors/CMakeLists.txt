# pendant::sensors: measurement models h(x) and the seeded multi-rate sensor simulator (pure).
add_library(pendant_sensors src/sensor_simulator.cpp)
add_library(pendant::sensors ALIAS pendant_sensors)
target_include_directories(pendant_sensors PUBLIC include)
target_link_libraries(pendant_sensors PUBLIC pendant::model PRIVATE pendant::warnings)

# YAML loader for SensorParams (separate so the simulator itself stays free of file I/O).
add_library(pendant_sensors_config config/sensor_config.cpp)
add_library(pendant::sensors_config ALIAS pendant_sensors_config)
target_include_directories(pendant_sensors_config PUBLIC config/include)
target_link_libraries(pendant_sensors_config PUBLIC pendant::sensors pendant::config
                      PRIVATE pendant::warnings)

pendant_add_gtest(NAME sensors_test SOURCES test/sensors_test.cpp
                  LINK pendant::sensors pendant::sensors_config LABELS unit TIMEOUT 60)
