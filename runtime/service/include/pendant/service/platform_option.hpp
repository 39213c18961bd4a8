// The platform (od, pt, ma) a process runs for: `platform:` in the stack's config file, overridden
// by --platform on the command line.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "pendant/config/config_node.hpp"
#include "pendant/model/platform.hpp"

namespace pendant::service {

inline void add_platform_option(CLI::App& app, std::string& platform) {
  app.add_option("--platform", platform, "od | pt | ma (overrides `platform:` in the config file)")
      ->check(CLI::IsMember({"od", "pt", "ma"}));
}

/// @throws config::ConfigError for an invalid `platform:` value.
inline model::PlatformKind resolve_platform(const config::ConfigNode& root,
                                            const std::string& cli) {
  const std::string name =
      cli.empty() ? root.get_choice("platform", "pt", {"od", "pt", "ma"}) : cli;
  return *model::parse_platform(name);  // both paths are restricted to the three names
}

}  // namespace pendant::service
