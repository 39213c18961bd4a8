# imu_ingest service: FC sensor topics -> validated measurement.
add_executable(imu_ingest main.cpp imu_ingest_node.cpp px4_source.cpp)
target_link_libraries(imu_ingest PRIVATE pendant::service pendant::ingest_wire pendant::ingest_config pendant::warnings)
install(TARGETS imu_ingest RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
