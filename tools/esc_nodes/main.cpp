// esc_nodes: simulated DroneCAN ESC nodes on a bus, publishing what they decoded (see
// esc_nodes_node.hpp). Simulation only.
#include "esc_nodes_node.hpp"

int main(int argc, char** argv) {
  return pendant::service::run_service<pendant::esc_nodes::EscNodesNode>(argc, argv, "esc_nodes");
}
