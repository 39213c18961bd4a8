# imu_ingest service: FC sensor topics -> validated measurement.
# The node is a library of its own: this folder's main and pendant-composed (services/composed)
# both run it.
add_library(pendant_imu_ingest_node STATIC imu_ingest_node.cpp px4_source.cpp)
add_library(pendant::imu_ingest_node ALIAS pendant_imu_ingest_node)
target_include_directories(pendant_imu_ingest_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pendant_imu_ingest_node PUBLIC pendant::service pendant::ingest_wire
                      pendant::ingest_config PRIVATE pendant::warnings)
add_executable(imu_ingest main.cpp)
target_link_libraries(imu_ingest PRIVATE pendant::imu_ingest_node pendant::warnings)
install(TARGETS imu_ingest RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
