# esc_output service: wrench command -> bounded allocation -> DroneCAN RawCommand on SocketCAN.
add_executable(esc_output main.cpp esc_output_node.cpp px4_output.cpp)
target_link_libraries(esc_output PRIVATE pendant::service pendant::actuation pendant::actuation_config
                      pendant::dronecan pendant::socketcan pendant::motor pendant::warnings)
install(TARGETS esc_output RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
