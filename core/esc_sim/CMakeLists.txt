# pendant::esc_sim: a simulated DroneCAN ESC node. Pure: frames in, frames out, time passed in.
add_library(pendant_esc_sim src/esc_node.cpp)
add_library(pendant::esc_sim ALIAS pendant_esc_sim)
target_include_directories(pendant_esc_sim PUBLIC include)
target_link_libraries(pendant_esc_sim PUBLIC pendant::dronecan pendant::motor PRIVATE pendant::warnings)

pendant_add_gtest(NAME esc_sim_test SOURCES test/esc_node_test.cpp
  LINK pendant::esc_sim pendant::allocation_guard LABELS unit TIMEOUT 30)
