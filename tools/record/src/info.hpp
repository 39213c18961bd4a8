// pendant-record --info: what a recording holds, per channel: messages, rate, gaps, time span.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pendant::record {

struct ChannelSummary {
  std::string topic, schema;
  std::uint64_t messages = 0;
  std::uint64_t first_ns = 0, last_ns = 0;  ///< log times
  double rate_hz = 0.0;                     ///< (messages - 1) / span
  double median_period_ms = 0.0;
  double max_gap_ms = 0.0;  ///< longest time between two consecutive messages
  std::uint64_t gaps = 0;   ///< intervals longer than 3 median periods
};

struct FileSummary {
  std::uint64_t messages = 0, chunks = 0;
  std::uint64_t start_ns = 0, end_ns = 0;
  bool complete = false, truncated = false;
  std::string error;
  std::vector<ChannelSummary> channels;
};

FileSummary summarize(std::span<const std::uint8_t> file);
std::string to_text(const FileSummary& s);
std::string to_json(const FileSummary& s);

}  // namespace pendant::record
