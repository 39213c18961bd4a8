# esc_output service: wrench command -> bounded allocation -> DroneCAN RawCommand on SocketCAN.

# The ESCs' Status transfers as the EscTelemetry report (pure, tested alone).
add_library(pendant_esc_telemetry STATIC esc_telemetry.cpp)
target_link_libraries(pendant_esc_telemetry PUBLIC pendant::msg pendant::dronecan PRIVATE pendant::warnings)
pendant_add_gtest(NAME esc_telemetry_test SOURCES test/esc_telemetry_test.cpp
  LINK pendant_esc_telemetry pendant::allocation_guard LABELS unit TIMEOUT 30)

# The node is a library of its own: this folder's main and pendant-composed (services/composed)
# both run it.
add_library(pendant_esc_output_node STATIC esc_output_node.cpp px4_output.cpp)
add_library(pendant::esc_output_node ALIAS pendant_esc_output_node)
target_include_directories(pendant_esc_output_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pendant_esc_output_node PUBLIC pendant::service pendant::actuation
                      pendant::actuation_config pendant::dronecan pendant::socketcan pendant::motor
                      pendant_esc_telemetry PRIVATE pendant::warnings)
add_executable(esc_output main.cpp)
target_link_libraries(esc_output PRIVATE pendant::esc_output_node pendant::warnings)
install(TARGETS esc_output RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
