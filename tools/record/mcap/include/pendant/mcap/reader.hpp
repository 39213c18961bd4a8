// pendant::mcap::read: a sequential MCAP reader for Pendant's own tools (pendant-record --info,
// pendant-replay). Pure: it parses bytes given to it. It reads the data section in file order
// (schemas, channels, messages inside chunks or outside), checks every chunk's CRC, and stops
// cleanly at the first incomplete record, so a file cut short by a crash reads up to its last
// complete record. The tests check what it reads against the official readers (tests/record).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>

#include "pendant/mcap/writer.hpp"

namespace pendant::mcap {

struct SchemaInfo {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};

struct ChannelInfo {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};

struct MessageView {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;
  std::span<const std::uint8_t> data;
};

struct ReadResult {
  std::map<std::uint16_t, SchemaInfo> schemas;
  std::map<std::uint16_t, ChannelInfo> channels;
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::string profile, library;
  bool complete = false;   ///< DataEnd, Footer and the trailing magic were read
  bool truncated = false;  ///< the bytes ended inside a record (a crash, a copy in progress)
  std::string error;       ///< a malformed record or a CRC mismatch (reading stopped there)
  std::optional<Statistics> statistics;  ///< from the summary, when present
};

using MessageCallback = std::function<void(const ChannelInfo&, const MessageView&)>;

/// Reads `file` (the whole file's bytes) calling `on_message` for every message in file order.
ReadResult read(std::span<const std::uint8_t> file, const MessageCallback& on_message);

}  // namespace pendant::mcap
