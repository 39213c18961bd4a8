# controller service: estimate -> body wrench command (LQR / PD+, swappable at run time).
# The node is a library of its own: this folder's main and pendant-composed (services/composed)
# both run it.
add_library(pendant_controller_node STATIC controller_node.cpp)
add_library(pendant::controller_node ALIAS pendant_controller_node)
target_include_directories(pendant_controller_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pendant_controller_node PUBLIC pendant::service pendant::controller_switch
                      pendant::control_config pendant::actuation_config pendant::model_config
                      PRIVATE pendant::warnings)
add_executable(controller main.cpp)
target_link_libraries(controller PRIVATE pendant::controller_node pendant::warnings)
install(TARGETS controller RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
