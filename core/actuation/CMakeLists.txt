# pendant::actuation: esc_output's decisions (arming, command watchdog, allocation to thrusts and
# DroneCAN command values) and the hot standby's publishing rule (standby_gate.hpp, the other half
# of esc_output's failover), pure and allocation-free. services/esc_output and services/controller
# wire them to DDS and CAN.
add_library(pendant_actuation src/esc_output_logic.cpp)
add_library(pendant::actuation ALIAS pendant_actuation)
target_include_directories(pendant_actuation PUBLIC include)
target_link_libraries(pendant_actuation PUBLIC pendant::allocation pendant::model pendant::motor PRIVATE pendant::warnings)

add_library(pendant_actuation_config config/esc_output_config.cpp)
add_library(pendant::actuation_config ALIAS pendant_actuation_config)
target_include_directories(pendant_actuation_config PUBLIC config/include)
target_link_libraries(pendant_actuation_config PUBLIC pendant::actuation pendant::config PRIVATE pendant::warnings)

pendant_add_gtest(NAME actuation_test SOURCES test/esc_output_logic_test.cpp
                  LINK pendant::actuation pendant::actuation_config pendant::allocation_guard LABELS unit)
pendant_add_gtest(NAME standby_gate_test SOURCES test/standby_gate_test.cpp
                  LINK pendant::actuation pendant::allocation_guard LABELS unit)
