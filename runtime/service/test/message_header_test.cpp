// The sample header's provenance rules (idl/header.idl, message_header.hpp): a derived sample keeps
// its source's sample time and identity and appends its input's publish time to the in-band hop
// trace; a chain deeper than the trace keeps its first hops.
#include "pendant/service/message_header.hpp"

#include <gtest/gtest.h>

namespace pendant::service {
namespace {

TEST(MessageHeader, SourceSampleIsItsOwnSourceWithAnEmptyTrace) {
  const msg::SampleHeader h = source_header(5'000, 7);
  EXPECT_EQ(h.timestamp_sample, 5'000u);
  EXPECT_EQ(h.seq, 7u);
  EXPECT_EQ(h.source_seq, 7u);
  EXPECT_EQ(h.source_timestamp_sample, 5'000u);
  EXPECT_EQ(h.upstream_count, 0u);
  EXPECT_GE(h.timestamp, 1u);
}

TEST(MessageHeader, EachHopAppendsItsInputsPublishTime) {
  // sensor -> measurement -> estimate -> command -> report, as the stack's chain.
  msg::SampleHeader sensor = source_header(1'000, 42);
  sensor.timestamp = 1'100;  // published
  msg::SampleHeader h = sensor;
  const std::uint64_t published[] = {1'100, 1'300, 1'600, 2'000};
  for (int hop = 0; hop < 4; ++hop) {
    h.timestamp = published[hop];  // what the stage wrote (fixed here instead of the clock)
    h = derived_header(h, 100 + static_cast<std::uint64_t>(hop));
    EXPECT_EQ(h.upstream_count, static_cast<std::uint32_t>(hop + 1));
  }
  EXPECT_EQ(h.seq, 103u);
  EXPECT_EQ(h.source_seq, 42u);
  EXPECT_EQ(h.source_timestamp_sample, 1'000u);
  EXPECT_EQ(h.timestamp_sample, 1'000u);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(h.upstream_published[static_cast<std::size_t>(i)], published[i]);
}

TEST(MessageHeader, ALongerChainKeepsItsFirstHops) {
  msg::SampleHeader h = source_header(1'000, 1);
  for (std::uint64_t hop = 0; hop < 6; ++hop) {
    h.timestamp = 10 * (hop + 1);
    h = derived_header(h, hop);
  }
  EXPECT_EQ(h.upstream_count, 4u);
  EXPECT_EQ(h.upstream_published[0], 10u);
  EXPECT_EQ(h.upstream_published[3], 40u);
}

}  // namespace
}  // namespace pendant::service
