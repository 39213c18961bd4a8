# estimator service: measurement + applied wrench -> joint-state estimate (EKF).
# The node is a library of its own: this folder's main and pendant-composed (services/composed)
# both run it.
add_library(pendant_estimator_node STATIC estimator_node.cpp)
add_library(pendant::estimator_node ALIAS pendant_estimator_node)
target_include_directories(pendant_estimator_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pendant_estimator_node PUBLIC pendant::service pendant::estimation_wire
                      pendant::estimation_config pendant::model_config PRIVATE pendant::warnings)
add_executable(estimator main.cpp)
target_link_libraries(estimator PRIVATE pendant::estimator_node pendant::warnings)
install(TARGETS estimator RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
