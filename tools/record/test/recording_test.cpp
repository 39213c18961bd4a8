// pendant-record's parts apart from DDS: publish_time read from the CDR header (both byte orders),
// the bounded queue, rotation by size and by duration, and every rotated file complete and
// readable.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "pendant/mcap/reader.hpp"
#include "recording.hpp"
#include "topics.hpp"

namespace pendant::record {
namespace {

std::vector<std::uint8_t> slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(HeaderTimestamp, ReadsEitherByteOrderAtTheGeneratedOffset) {
  std::vector<std::uint8_t> le = {0x00, 0x01, 0x00, 0x00};  // CDR_LE
  std::vector<std::uint8_t> be = {0x00, 0x00, 0x00, 0x00};  // CDR_BE
  const std::uint64_t t = 0x0102030405060708ULL;
  for (int i = 0; i < 16; ++i) {
    le.push_back(i < 8 ? std::uint8_t{0} : static_cast<std::uint8_t>(t >> (8 * (i - 8))));
    be.push_back(i < 8 ? std::uint8_t{0} : static_cast<std::uint8_t>(t >> (8 * (15 - i))));
  }
  EXPECT_EQ(header_timestamp(le, 8), t);
  EXPECT_EQ(header_timestamp(be, 8), t);
  EXPECT_EQ(header_timestamp(le, -1), 0U);
  EXPECT_EQ(header_timestamp(std::span(le).first(12), 8), 0U);  // too short
}

TEST(Topics, EveryTopicHasItsIdlSchemaAndHeaderOffset) {
  const auto topics = recorded_topics();
  ASSERT_GE(topics.size(), 14U);
  for (const auto& t : topics) {
    EXPECT_EQ(t.schema_name, t.ops->type_name);
    const auto short_name = t.schema_name.substr(t.schema_name.rfind(':') + 1);
    EXPECT_NE(t.schema_idl.find("struct " + std::string(short_name) + " {"), std::string::npos)
        << t.topic;
    EXPECT_EQ(t.schema_idl.find("#include"), std::string::npos) << t.topic;
    // XCDR1 offsets of SampleHeader.timestamp: 8 when the header is first, 16 after a 4-byte key.
    EXPECT_EQ(t.header_timestamp_offset, t.topic == "pendant/control/wrench" ? 16 : 8) << t.topic;
  }
}

TEST(SampleQueue, HoldsItsCapacityThenRefuses) {
  SampleQueue q(3);
  for (int i = 0; i < 3; ++i) {
    auto* s = q.begin_push();
    ASSERT_NE(s, nullptr);
    s->size = static_cast<std::uint32_t>(i);
    q.commit_push();
  }
  EXPECT_EQ(q.begin_push(), nullptr);
  const auto* oldest = q.front();
  ASSERT_NE(oldest, nullptr);
  const std::uint32_t oldest_size = oldest != nullptr ? oldest->size : 99U;
  EXPECT_EQ(oldest_size, 0U);
  q.pop();
  EXPECT_NE(q.begin_push(), nullptr);
}

class RecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("recording_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(RecordingTest, RotatesBySizeAndByDurationAndEveryFileIsComplete) {
  for (const bool by_size : {true, false}) {
    RecordingOptions o;
    o.out = dir_ / (by_size ? "size.mcap" : "time.mcap");
    o.chunk_size = 4096;
    o.sync = false;
    if (by_size) {
      o.max_bytes = 256 * 1024;
    } else {
      o.max_duration_ns = 1'000'000'000;
    }
    const auto topics = recorded_topics();
    std::uint64_t n = 0;
    {
      Recording r(o, topics);
      std::vector<std::uint8_t> cdr(200, 0);
      std::uint32_t x = 12345;
      for (std::uint64_t i = 0; i < 2500; ++i) {  // 5 s at 500 Hz
        // A new pseudo-random payload per message: incompressible, so that the size rotates.
        for (auto& b : cdr) b = static_cast<std::uint8_t>((x = x * 1664525U + 1013904223U) >> 24);
        cdr[0] = 0x00;
        cdr[1] = 0x01;
        const std::uint64_t t = 1'000'000'000 + i * 2'000'000;
        for (int b = 0; b < 8; ++b)
          cdr[12 + static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(t >> (8 * b));
        r.write(0, t, cdr);
        r.tick(t);
        ++n;
      }
      r.close();
      EXPECT_GE(r.files().size(), by_size ? 2U : 5U);
      EXPECT_EQ(r.written()[0], n);
    }
    std::uint64_t read_back = 0;
    for (const auto& f : std::filesystem::directory_iterator(dir_)) {
      if (f.path().filename().string().rfind(by_size ? "size" : "time", 0) != 0) continue;
      const auto bytes = slurp(f.path());
      // At most one chunk beyond the limit, plus the summary (which repeats the schemas).
      if (by_size) {
        EXPECT_LE(bytes.size(), 256U * 1024U + 4096U + 64U * 1024U) << f.path();
      }
      std::uint64_t last = 0;
      const auto res =
          mcap::read(bytes, [&](const mcap::ChannelInfo& c, const mcap::MessageView& m) {
            EXPECT_EQ(c.topic, topics[0].topic);
            EXPECT_EQ(m.publish_time, m.log_time);  // the header's timestamp, written above
            EXPECT_GE(m.log_time, last);
            last = m.log_time;
            ++read_back;
          });
      EXPECT_TRUE(res.complete) << f.path() << ": " << res.error;
      EXPECT_EQ(res.channels.size(), topics.size());
    }
    EXPECT_EQ(read_back, n);
  }
}

TEST_F(RecordingTest, ChunksCloseWithinTheFlushInterval) {
  RecordingOptions o;
  o.out = dir_ / "flush.mcap";
  o.flush_interval_ns = 500'000'000;
  o.sync = false;
  Recording r(o, recorded_topics());
  std::vector<std::uint8_t> cdr(64, 0);
  cdr[1] = 0x01;
  r.write(0, 1'000'000'000, cdr);
  r.tick(1'400'000'000);
  EXPECT_EQ(mcap::read(slurp(o.out), {}).messages, 0U);  // still in the open chunk
  r.tick(1'500'000'000);
  EXPECT_EQ(mcap::read(slurp(o.out), {}).messages, 1U);  // on disk, without close()
}

}  // namespace
}  // namespace pendant::record
