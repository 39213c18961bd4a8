# plant_sim: the real-time simulated platform closing the loop over DDS and SocketCAN.
add_executable(plant_sim main.cpp plant_sim_node.cpp px4_fc.cpp)
target_link_libraries(plant_sim PRIVATE pendant::service pendant::model_config pendant::allocation
                      pendant::sensors pendant::sensors_config pendant::esc_sim pendant::dronecan
                      pendant::socketcan pendant::ingest pendant::metrics pendant::motor nlohmann_json::nlohmann_json
                      pendant::warnings)
install(TARGETS plant_sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# --remote-escs: the thrusts of ESC nodes in another process (tools/esc_nodes), pure and tested.
target_sources(plant_sim PRIVATE remote_escs.cpp)
pendant_add_gtest(NAME plant_sim_remote_escs_test SOURCES test/remote_escs_test.cpp remote_escs.cpp
  LINK pendant::msg pendant::allocation LABELS unit TIMEOUT 30)
