// Test helper shared by the arbitration tests (esc_output_logic_test, standby_gate_test): a
// command of one channel with Fx only, answering the 500 Hz sensor sample taken at sample_ns.
#pragma once

#include <cstdint>

#include "pendant/actuation/esc_output_logic.hpp"

namespace pendant::actuation::test_support {

inline WrenchCommand on_channel(std::uint32_t channel, double fx, std::uint64_t sample_ns,
                                std::uint64_t received_ns) {
  constexpr std::uint64_t kSamplePeriodNs = 2'000'000;  // 500 Hz: the sequence number follows
  WrenchCommand c;
  c.wrench_b << fx, 0.0, 0.0, 0.0, 0.0, 0.0;
  c.channel = channel;
  c.source_sample_ns = sample_ns;
  c.received_ns = received_ns;
  c.source_seq = static_cast<std::uint32_t>(sample_ns / kSamplePeriodNs);
  return c;
}

}  // namespace pendant::actuation::test_support
