# esc_output service: wrench command -> bounded allocation -> DroneCAN RawCommand on SocketCAN.
add_executable(esc_output main.cpp esc_output_node.cpp px4_output.cpp)
target_link_libraries(esc_output PRIVATE pendant::service pendant::actuation pendant::actuation_config
                      pendant::dronecan pendant::socketcan pendant::motor pendant::warnings)
install(TARGETS esc_output RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The ESCs' Status transfers as the EscTelemetry report (pure, tested alone).
add_library(pendant_esc_telemetry STATIC esc_telemetry.cpp)
target_link_libraries(pendant_esc_telemetry PUBLIC pendant::msg pendant::dronecan PRIVATE pendant::warnings)
target_link_libraries(esc_output PRIVATE pendant_esc_telemetry)
pendant_add_gtest(NAME esc_telemetry_test SOURCES test/esc_telemetry_test.cpp
  LINK pendant_esc_telemetry pendant::allocation_guard LABELS unit TIMEOUT 30)
