// Checks the generated neutral code against independent facts: random_fill produces what the
// generator's contract promises, diff() finds exactly the field that was changed, and the
// neutral -> vendor -> neutral round trip of every topic type is the identity for both vendors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <tuple>

#include <dds/dds.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "pendant/msg/all.hpp"
#include "pendant/testing/allocation_guard.hpp"

namespace {

using pendant::msg::Traits;

template <typename T>
void round_trip_both_vendors() {
  std::mt19937_64 rng(42);
  T in{};
  pendant::msg::random_fill(in, rng);
  const auto& ops = Traits<T>::ops();
  EXPECT_EQ(ops.neutral_size, sizeof(T));
  EXPECT_EQ(ops.type_name, Traits<T>::kTypeName);

  // Cyclone: the C sample is plain memory of the descriptor's size.
  const auto* desc = static_cast<const dds_topic_descriptor_t*>(ops.cyclone_descriptor);
  ASSERT_NE(desc, nullptr);
  EXPECT_STREQ(desc->m_typename, std::string(Traits<T>::kTypeName).c_str());
  std::vector<std::max_align_t> cy(desc->m_size / sizeof(std::max_align_t) + 1);
  ops.to_cyclone(&in, cy.data());
  T out_cy{};
  ops.from_cyclone(cy.data(), &out_cy);
  std::vector<std::string> d;
  pendant::msg::diff(in, out_cy, "", d);
  EXPECT_TRUE(d.empty()) << Traits<T>::kTypeName << " cyclone: " << (d.empty() ? "" : d.front());

  // Fast DDS: the sample comes from the type's createData().
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(
      static_cast<eprosima::fastdds::dds::TopicDataType*>(ops.new_fastdds_type()));
  EXPECT_EQ(type->getName(), std::string(Traits<T>::kTypeName));
  void* fd = type->createData();
  T out_fd{};
  {
    pendant::testing::AllocationGuard guard;  // the hot-path conversions never allocate
    ops.to_fastdds(&in, fd);
    ops.from_fastdds(fd, &out_fd);
    ops.to_cyclone(&in, cy.data());
    ops.from_cyclone(cy.data(), &out_cy);
    EXPECT_EQ(guard.allocations(), 0U) << Traits<T>::kTypeName;
  }
  type->deleteData(fd);
  d.clear();
  pendant::msg::diff(in, out_fd, "", d);
  EXPECT_TRUE(d.empty()) << Traits<T>::kTypeName << " fastdds: " << (d.empty() ? "" : d.front());
  EXPECT_EQ(in, out_fd);
}

TEST(MsgGenerated, EveryTopicRoundTripsThroughBothVendors) {
  std::apply([](auto... t) { (round_trip_both_vendors<decltype(t)>(), ...); },
             pendant::msg::AllTopics{});
}

TEST(MsgGenerated, DiffNamesTheChangedFieldOnly) {
  std::mt19937_64 rng(7);
  pendant::msg::EscTelemetry a{};
  pendant::msg::random_fill(a, rng);
  auto b = a;
  b.esc[3].rpm += 1;
  std::vector<std::string> d;
  pendant::msg::diff(a, b, "", d);
  ASSERT_EQ(d.size(), 1U);
  EXPECT_EQ(d[0], "esc[3].rpm");
  EXPECT_NE(a, b);
}

TEST(MsgGenerated, RandomFillGivesFiniteNumbersAndTerminatedText) {
  std::mt19937_64 rng(3);
  pendant::msg::ServiceHealth h{};
  pendant::msg::random_fill(h, rng);
  EXPECT_TRUE(std::isfinite(h.loop_rate_hz));
  EXPECT_EQ(h.service_name.back(), '\0');
  EXPECT_EQ(std::strlen(h.service_name.data()), h.service_name.size() - 1);
  EXPECT_LT(static_cast<std::uint32_t>(h.state), pendant::msg::kLifecycleStateCount);
}

}  // namespace
