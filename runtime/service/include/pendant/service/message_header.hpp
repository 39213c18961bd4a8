// Filling the SampleHeader every message carries (idl/header.idl): the sample time and sensor
// provenance are inherited from the input a sample derives from, so latency can be traced from any
// message back to the sensor sample (source_seq, source_timestamp_sample) without extra clocks.
// Each derived sample also appends its input's publish time to upstream_published (the in-band hop
// trace), so the last message of the chain carries every hop's publish time.
#pragma once

#include <cstdint>

#include "pendant/msg/header.hpp"
#include "pendant/rt/clock.hpp"

namespace pendant::service {

/// Header of a sample derived from `input`: same timestamp_sample and source, own seq, published
/// now, and input's publish time appended to the upstream trace (a chain longer than the array
/// keeps its first hops).
inline msg::SampleHeader derived_header(const msg::SampleHeader& input,
                                        std::uint64_t seq) noexcept {
  msg::SampleHeader h = input;
  h.seq = seq;
  h.timestamp = rt::monotonic_ns();
  if (h.upstream_count < h.upstream_published.size()) {
    h.upstream_published[h.upstream_count++] = input.timestamp;
  }
  return h;
}

/// Header of an original sample (a sensor sample, a command): it is its own source.
inline msg::SampleHeader source_header(std::uint64_t t_sample_ns, std::uint64_t seq) noexcept {
  msg::SampleHeader h{};
  h.timestamp_sample = t_sample_ns;
  h.seq = seq;
  h.source_seq = seq;
  h.source_timestamp_sample = t_sample_ns;
  h.timestamp = rt::monotonic_ns();
  return h;
}

}  // namespace pendant::service
