#include "pendant/dds/px4_topic.hpp"

#include <CLI/CLI.hpp>

#include <cctype>
#include <charconv>
#include <stdexcept>
#include <vector>

namespace pendant::dds {

namespace {

bool valid_segment(std::string_view s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s.front()))) return false;
  for (const char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

}  // namespace

void check_px4_namespace(std::string_view what, std::string_view ns) {
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = ns.find('/', start);
    const std::string_view seg =
        ns.substr(start, slash == std::string_view::npos ? slash : slash - start);
    if (!valid_segment(seg)) {
      throw std::invalid_argument(
          std::string(what) + ": '" + std::string(ns) +
          "': a namespace is segments of letters, digits and _ separated by single /, none "
          "starting with a digit (e.g. uav_1)");
    }
    if (slash == std::string_view::npos) return;
    start = slash + 1;
  }
}

void parse_px4_version(std::string_view what, std::string_view text, Px4TopicOptions& options) {
  const std::size_t eq = text.find('=');
  const std::string_view name = text.substr(0, eq);
  std::uint32_t version = 0;
  bool ok = eq != std::string_view::npos && valid_segment(name);
  if (ok) {
    const std::string_view n = text.substr(eq + 1);
    const auto r = std::from_chars(n.data(), n.data() + n.size(), version);
    ok = !n.empty() && r.ec == std::errc() && r.ptr == n.data() + n.size();
  }
  if (!ok) {
    throw std::invalid_argument(std::string(what) + ": '" + std::string(text) +
                                "': expected topic=N, e.g. vehicle_attitude=1 (the message's "
                                "MESSAGE_VERSION)");
  }
  options.versions[std::string(name)] = version;
}

std::string px4_topic(const Px4TopicOptions& options, Px4Direction direction,
                      std::string_view name) {
  if (!valid_segment(name)) {
    throw std::invalid_argument("PX4 topic name '" + std::string(name) +
                                "': expected letters, digits and _");
  }
  std::string t = "rt/";
  if (!options.ns.empty()) {
    check_px4_namespace("PX4 namespace", options.ns);
    t += options.ns;
    t += '/';
  }
  t += direction == Px4Direction::kOut ? "fmu/out/" : "fmu/in/";
  t += name;
  if (const auto it = options.versions.find(name); it != options.versions.end() && it->second > 0)
    t += "_v" + std::to_string(it->second);
  return t;
}

void add_px4_cli_options(CLI::App& app, Px4TopicOptions& options) {
  app.add_option_function<std::string>(
      "--px4-namespace",
      [&options](const std::string& v) {
        try {
          check_px4_namespace("namespace", v);
        } catch (const std::invalid_argument& e) {
          throw CLI::ValidationError("--px4-namespace", e.what());
        }
        options.ns = v;
      },
      "PX4's DDS namespace (uxrce_dds_client -n): topics rt/<ns>/fmu/...");
  app.add_option_function<std::vector<std::string>>(
      "--px4-version",
      [&options](const std::vector<std::string>& vs) {
        for (const auto& v : vs) {
          try {
            parse_px4_version("version", v, options);
          } catch (const std::invalid_argument& e) {
            throw CLI::ValidationError("--px4-version", e.what());
          }
        }
      },
      "topic=N: PX4 (v1.16+) names that topic <topic>_vN (its MESSAGE_VERSION; repeatable)");
}

}  // namespace pendant::dds
