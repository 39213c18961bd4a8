# estimator service: measurement + applied wrench -> joint-state estimate (EKF).
add_executable(estimator main.cpp estimator_node.cpp)
target_link_libraries(estimator PRIVATE pendant::service pendant::estimation_wire pendant::estimation_config
                      pendant::model_config pendant::warnings)
install(TARGETS estimator RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
