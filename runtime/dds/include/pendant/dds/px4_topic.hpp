// PX4's DDS topic names, as its uxrce_dds_client creates them through the Micro XRCE-DDS Agent:
//   rt/fmu/out/<name>        PX4 publishes        rt/fmu/in/<name>        PX4 subscribes
//   rt/<ns>/fmu/out/<name>   with a namespace (uxrce_dds_client -n <ns>, UXRCE_DDS_NS_IDX)
//   ..._v<N>                 from PX4 v1.16, for a message whose MESSAGE_VERSION N is above 0
// ("rt/" is ROS 2's prefix for topics on DDS). The type names are px4_msgs::msg::dds_::<Type>_
// (idl/px4). Every name built here is one both vendors accept: Cyclone DDS refuses topic names with
// characters other than letters, digits, '_' and '/' (Fast DDS accepts any), so the namespace is
// checked against that rule and ROS 2's (no empty segment, no segment starting with a digit).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace CLI {
class App;
}

namespace pendant::dds {

enum class Px4Direction { kOut, kIn };  ///< kOut: PX4 publishes (fmu/out); kIn: PX4 subscribes

struct Px4TopicOptions {
  std::string ns;  ///< vehicle namespace, e.g. "uav_1" (empty: none)
  /// MESSAGE_VERSION per topic name ("vehicle_attitude" -> 1 gives "vehicle_attitude_v1"); a
  /// topic not listed, or with 0, has no suffix (PX4 v1.14/v1.15, and version-0 messages of v1.16).
  std::map<std::string, std::uint32_t, std::less<>> versions;
};

/// Checks a namespace: segments of letters, digits and '_' separated by single '/', none starting
/// with a digit. @throws std::invalid_argument naming `what` and the value.
void check_px4_namespace(std::string_view what, std::string_view ns);

/// "name=N" (N a non-negative integer, name a PX4 topic name) into options.versions.
/// @throws std::invalid_argument naming `what` and the value.
void parse_px4_version(std::string_view what, std::string_view text, Px4TopicOptions& options);

/// The DDS topic name of PX4 topic `name` (e.g. "vehicle_attitude"). @throws
/// std::invalid_argument when the namespace or the name is not a valid topic name part.
std::string px4_topic(const Px4TopicOptions& options, Px4Direction direction,
                      std::string_view name);

/// Adds `--px4-namespace NS` and `--px4-version NAME=N` (repeatable) to `app`, filling `options`
/// (bad values are CLI11 validation errors).
void add_px4_cli_options(CLI::App& app, Px4TopicOptions& options);

}  // namespace pendant::dds
