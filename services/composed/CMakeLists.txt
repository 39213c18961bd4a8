# pendant-composed: the services as threads of one process (README.md), over the same node
# libraries as the services' own executables.
add_executable(pendant-composed main.cpp)
target_link_libraries(pendant-composed PRIVATE pendant::esc_output_node pendant::controller_node
                      pendant::estimator_node pendant::imu_ingest_node pendant::warnings)
install(TARGETS pendant-composed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The composed start: a configuration error in one node fails it naming the node (status 2, no node
# active), the four come up and stop on SIGTERM, the command-line refusals (test/ script's docstring).
pendant_add_test(NAME composed_start_test
  COMMAND ${PENDANT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test/composed_start_test.py
          --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --config ${CMAKE_SOURCE_DIR}/deploy/config/pendant.yaml
          --out ${CMAKE_CURRENT_BINARY_DIR}/composed_start_test
  LABELS dds TIMEOUT 120 ENV PENDANT_DOMAIN=185)
