// controller: LQR / PD+ body wrench from the estimate, swappable at run time (controller_node.hpp).
#include "controller_node.hpp"

int main(int argc, char** argv) {
  return pendant::service::run_service<pendant::controller::ControllerNode>(argc, argv,
                                                                            "controller");
}
