// esc_output: allocation and DroneCAN ESC commands on SocketCAN (see esc_output_node.hpp).
#include "esc_output_node.hpp"

int main(int argc, char** argv) {
  return pendant::service::run_service<pendant::esc_output::EscOutputNode>(argc, argv,
                                                                           "esc_output");
}
