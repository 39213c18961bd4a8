# pendant::dds: the vendor-neutral DDS API (participant, typed writer/reader, wait set, QoS profiles
# by name), with the Cyclone DDS and Fast DDS backends both linked into every binary.
find_package(CycloneDDS REQUIRED)
find_package(fastrtps REQUIRED)
find_package(tinyxml2 REQUIRED)

add_library(pendant_dds src/dds.cpp src/qos_profile.cpp src/cyclone_backend.cpp
            src/fastdds_backend.cpp src/security.cpp src/px4_topic.cpp src/raw_reader.cpp
            src/raw_cyclone.cpp src/raw_fastdds.cpp)
add_library(pendant::dds ALIAS pendant_dds)
target_include_directories(pendant_dds PUBLIC include)
target_link_libraries(pendant_dds PUBLIC pendant::msg pendant::clock PRIVATE CycloneDDS::ddsc fastrtps tinyxml2::tinyxml2
                      CLI11::CLI11 Threads::Threads pendant::warnings)
target_compile_definitions(pendant_dds PRIVATE
                           PENDANT_SOURCE_QOS_DIR="${CMAKE_SOURCE_DIR}/deploy/dds")
# Installed layout: <prefix>/bin/<exe> finds <prefix>/share/pendant/dds (see find_qos_dir()).
install(DIRECTORY ${CMAKE_SOURCE_DIR}/deploy/dds/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pendant/dds)

pendant_add_gtest(NAME dds_api_test SOURCES test/dds_api_test.cpp
                  LINK pendant::dds pendant::allocation_guard LABELS unit dds TIMEOUT 60)
pendant_add_gtest(NAME dds_stop_signal_test SOURCES test/stop_on_signal_test.cpp
                  LINK pendant::dds LABELS unit dds TIMEOUT 60)
pendant_add_gtest(NAME px4_topic_test SOURCES test/px4_topic_test.cpp LINK pendant::dds CLI11::CLI11
                  LABELS unit)
pendant_add_gtest(NAME dds_raw_reader_test SOURCES test/raw_reader_test.cpp
                  LINK pendant::dds fastrtps fastcdr LABELS unit dds TIMEOUT 90)
