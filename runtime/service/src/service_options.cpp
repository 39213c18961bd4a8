#include "pendant/service/service_options.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>
#include <cstdlib>
#include <system_error>

namespace pendant::service {

namespace {
std::filesystem::path executable_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path{} : exe.parent_path();
}
}  // namespace

std::filesystem::path default_config_path() {
  if (const char* env = std::getenv("PENDANT_CONFIG"); env != nullptr && *env != '\0') return env;
  const auto exe_dir = executable_dir();
  const std::filesystem::path candidates[] = {
      exe_dir / "../etc/pendant/pendant.yaml",  // installed under a prefix
      "/etc/pendant/pendant.yaml",              // installed system-wide
      std::filesystem::path(PENDANT_SOURCE_DIR) / "deploy/config/pendant.yaml",  // build tree
  };
  for (const auto& c : candidates) {
    std::error_code ec;
    if (std::filesystem::exists(c, ec)) return std::filesystem::weakly_canonical(c, ec);
  }
  return {};
}

void add_service_options(CLI::App& app, ServiceOptions& options) {
  // The DDS options come from add_cli_options below, flags over the environment (PENDANT_DDS, ...):
  // a bad value there is a usage error, not an exception thrown before the CLI exists.
  options.dds = dds::ParticipantOptions{};
  options.dds.name = options.service;
  options.config_path = default_config_path();
  app.add_option("--config", options.config_path, "the stack's YAML configuration file")
      ->capture_default_str();
  app.add_option("--name", options.instance,
                 "instance name in health reports (default: service name)");
  app.add_flag("--inactive", options.start_inactive, "configure, then stay inactive (no outputs)");
  dds::add_cli_options(app, options.dds);
}

}  // namespace pendant::service
