# controller service: estimate -> body wrench command (LQR / PD+, swappable at run time).
add_executable(controller main.cpp controller_node.cpp)
target_link_libraries(controller PRIVATE pendant::service pendant::controller_switch pendant::control_config
                      pendant::actuation_config
                      pendant::model_config pendant::warnings)
install(TARGETS controller RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
