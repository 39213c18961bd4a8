// Reading a pendant-record MCAP file into a replay::RecordedRun: each channel's CDR decoded by the
// generated type support of its schema (the wire type name), no DDS.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "pendant/replay/replay.hpp"

namespace pendant::replay {

struct LoadReport {
  std::uint64_t messages = 0;
  std::uint64_t undecodable = 0;  ///< messages whose CDR did not decode (counted, skipped)
  bool complete = false;          ///< the file has its summary and footer
  std::string error;
};

/// Decodes the topics the replay uses from the bytes of an MCAP file.
RecordedRun load(std::span<const std::uint8_t> file, LoadReport& report);

}  // namespace pendant::replay
