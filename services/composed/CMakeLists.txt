# pendant-composed: the services as threads of one process (README.md), over the same node
# libraries as the services' own executables.
add_executable(pendant-composed main.cpp)
target_link_libraries(pendant-composed PRIVATE pendant::esc_output_node pendant::controller_node
                      pendant::estimator_node pendant::imu_ingest_node pendant::warnings)
install(TARGETS pendant-composed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
