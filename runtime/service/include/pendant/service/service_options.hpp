// Command line every Pendant service and plant_sim share:
//   --config FILE   the stack's YAML file (default: $PENDANT_CONFIG, else the installed
//                   <prefix>/etc/pendant/pendant.yaml, else the source tree's
//                   deploy/config/pendant.yaml)
//   --dds V         cyclonedds | fastdds (default $PENDANT_DDS, else cyclonedds)
//   --domain N      DDS domain id (default $PENDANT_DOMAIN, else 0)
//   --name NAME     instance name in health reports (default: the service name)
//   --inactive      configure but stay inactive (no outputs) instead of activating
#pragma once

#include <filesystem>
#include <string>

#include "pendant/dds/dds.hpp"

namespace CLI {
class App;
}

namespace pendant::service {

struct ServiceOptions {
  std::string service;   ///< fixed service name, e.g. "estimator"
  std::string instance;  ///< --name (default: service)
  std::filesystem::path config_path;
  dds::ParticipantOptions dds;
  bool start_inactive = false;
};

/// The default configuration file (see the file comment). Empty path if none exists.
std::filesystem::path default_config_path();

/// Adds the shared options to `app` with defaults from the environment.
void add_service_options(CLI::App& app, ServiceOptions& options);

}  // namespace pendant::service
