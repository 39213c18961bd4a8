// QoS profiles as read from deploy/dds/*_profiles.xml. Both files use Fast DDS's XML profile shape:
//   <profiles><data_writer profile_name="command"><topic><historyQos>..</historyQos></topic>
//   <qos><reliability>..</reliability><durability>..</durability><deadline>..</deadline>
//   <liveliness>..</liveliness><ownership>..</ownership></qos></data_writer> ... </profiles>
// Fast DDS loads its file natively; the Cyclone backend (Cyclone 0.10 has no QoS-profile loader)
// reads cyclonedds_profiles.xml with QosProfiles::load. Tests compare the two files.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pendant::dds {

struct QosProfile {
  enum class Reliability { kBestEffort, kReliable };
  enum class Durability { kVolatile, kTransientLocal };
  enum class History { kKeepLast, kKeepAll };
  enum class Liveliness { kAutomatic, kManualByParticipant, kManualByTopic };
  enum class Ownership { kShared, kExclusive };

  std::string name;
  Reliability reliability = Reliability::kReliable;
  std::chrono::nanoseconds max_blocking_time{std::chrono::milliseconds(100)};
  Durability durability = Durability::kVolatile;
  History history = History::kKeepLast;
  std::int32_t depth = 1;
  std::optional<std::chrono::nanoseconds> deadline;  ///< nullopt: infinite
  Liveliness liveliness = Liveliness::kAutomatic;
  std::optional<std::chrono::nanoseconds> lease_duration;       ///< nullopt: infinite
  std::optional<std::chrono::nanoseconds> announcement_period;  ///< nullopt: vendor default
  Ownership ownership = Ownership::kShared;

  bool operator==(const QosProfile&) const = default;
};

struct QosProfiles {
  std::filesystem::path file;
  std::map<std::string, QosProfile, std::less<>> writers;
  std::map<std::string, QosProfile, std::less<>> readers;

  /// Reads `file`. strict: every element must be one this parser understands (the Cyclone file);
  /// otherwise unknown elements are skipped (the Fast DDS file may hold Fast-only settings).
  /// Throws std::runtime_error "file: element: value: reason" on a bad or missing file.
  static QosProfiles load(const std::filesystem::path& file, bool strict);

  /// Throws std::invalid_argument naming the file and the known profiles when `name` is unknown.
  const QosProfile& writer(std::string_view name) const;
  const QosProfile& reader(std::string_view name) const;
};

}  // namespace pendant::dds
