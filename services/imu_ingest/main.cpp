// imu_ingest: validates the flight controller's sensor samples (see imu_ingest_node.hpp).
#include "imu_ingest_node.hpp"

int main(int argc, char** argv) {
  return pendant::service::run_service<pendant::imu_ingest::ImuIngestNode>(argc, argv,
                                                                           "imu_ingest");
}
