// estimator: the EKF of the joint state (see estimator_node.hpp).
#include "estimator_node.hpp"

int main(int argc, char** argv) {
  return pendant::service::run_service<pendant::estimator::EstimatorNode>(argc, argv, "estimator");
}
