// plant_sim: the simulated platform, flight controller and ESCs (see plant_sim_node.hpp).
#include "plant_sim_node.hpp"

int main(int argc, char** argv) {
  return pendant::service::run_service<pendant::plant_sim::PlantSimNode>(argc, argv, "plant_sim");
}
