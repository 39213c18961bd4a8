# esc_nodes: the simulated DroneCAN ESC nodes (core/esc_sim) as a process on a bus plant_sim does
# not see (the launcher runs it beside esc_output there: launch/README.md), publishing the thrusts
# they decoded over DDS for plant_sim --remote-escs. Simulation only: never installed on a vehicle.
add_executable(esc_nodes main.cpp esc_nodes_node.cpp)
target_link_libraries(esc_nodes PRIVATE pendant::service pendant::esc_sim pendant::allocation
                      pendant::socketcan pendant::warnings)
