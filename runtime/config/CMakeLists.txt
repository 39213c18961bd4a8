# pendant::config: validated YAML configuration (file, field and value in every error).
add_library(pendant_config src/config_node.cpp src/number_list.cpp)
add_library(pendant::config ALIAS pendant_config)
target_include_directories(pendant_config PUBLIC include)
target_link_libraries(pendant_config PUBLIC yaml-cpp PRIVATE pendant::warnings)

pendant_add_gtest(NAME config_node_test SOURCES test/config_node_test.cpp test/number_list_test.cpp
                  LINK pendant::config LABELS unit)
