# pendant::service: the frame every service's node fills in (shared command line, config file,
# lifecycle, health reporting, real-time setup, clean stop) and run_service(), a thin main().
add_library(pendant_service src/service_options.cpp src/health_reporter.cpp src/service_node.cpp
            src/run_nodes.cpp)
add_library(pendant::service ALIAS pendant_service)
target_include_directories(pendant_service PUBLIC include)
target_compile_definitions(pendant_service PRIVATE PENDANT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(pendant_service PUBLIC pendant::dds pendant::rt pendant::config pendant::model CLI11::CLI11
                      PRIVATE pendant::warnings)

pendant_add_gtest(NAME service_header_test SOURCES test/message_header_test.cpp
                  LINK pendant::service LABELS unit)
# Chaining (service_node.hpp): the next node runs on the writer's thread right after the write
# (Cyclone), never on two threads at once, no request left unserved, none taken after a stop.
pendant_add_gtest(NAME service_chain_test SOURCES test/chain_test.cpp
                  LINK pendant::service LABELS unit dds TIMEOUT 60 ENV PENDANT_DOMAIN=229)
