// pendant::mcap against the MCAP specification (https://mcap.dev/spec): the bytes of each record
// are decoded here by hand from the spec's field tables, independently of the writer's encoder. The
// official readers' view of real recordings is tested in tests/record (Node, @mcap/core).
#include <gtest/gtest.h>
#include <zstd.h>

#include <cstring>
#include <string>
#include <vector>

#include "pendant/mcap/reader.hpp"
#include "pendant/mcap/writer.hpp"

namespace pendant::mcap {
namespace {

std::uint64_t le(const std::vector<std::uint8_t>& b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i)
    v |= static_cast<std::uint64_t>(b.at(at + static_cast<std::size_t>(i))) << (8 * i);
  return v;
}

std::span<const std::uint8_t> bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

struct Record {
  std::uint8_t op;
  std::size_t at;     // offset of the opcode
  std::size_t body;   // offset of the body
  std::uint64_t len;  // body length
};

/// Splits `b` (from `from` to `to`) into records by the spec's framing: opcode u8, length u64.
std::vector<Record> records(const std::vector<std::uint8_t>& b, std::size_t from, std::size_t to) {
  std::vector<Record> out;
  std::size_t p = from;
  while (p < to) {
    Record r{b.at(p), p, p + 9, le(b, p + 1, 8)};
    out.push_back(r);
    p = r.body + r.len;
  }
  EXPECT_EQ(p, to);
  return out;
}

std::vector<std::uint8_t> write_sample(bool compress, std::size_t chunk_size = 1 << 20) {
  BufferSink sink;
  Writer::Options o;
  o.profile = "";
  o.compress = compress;
  o.chunk_size = chunk_size;
  Writer w(sink, o);
  const std::string idl = "module m { struct A { double x; }; };";
  const auto s = w.add_schema("m::A", "omgidl", bytes(idl));
  const auto c0 = w.add_channel(s, "a", "cdr");
  const auto c1 = w.add_channel(s, "b", "cdr", {{"k", "v"}});
  const std::string payload("\x00\x01\x00\x00payload!", 12);  // CDR-like: NULs inside
  for (std::uint32_t i = 0; i < 10; ++i) {
    w.write_message(i % 2 == 0 ? c0 : c1, i, 1000 + i, 500 + i, bytes(payload));
  }
  w.close();
  return sink.data;
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  // CRC-32/ISO-HDLC check value of "123456789" (the catalogue's), the CRC MCAP specifies.
  const std::string s = "123456789";
  EXPECT_EQ(crc32(bytes(s)), 0xCBF43926U);
  EXPECT_EQ(crc32_update(crc32(bytes(s.substr(0, 4))), bytes(s.substr(4))), 0xCBF43926U);
}

TEST(McapWriter, FileStartsAndEndsWithMagicAndHeaderFollows) {
  const auto b = write_sample(true);
  const std::uint8_t magic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
  ASSERT_GT(b.size(), 16U);
  EXPECT_EQ(std::memcmp(b.data(), magic, 8), 0);
  EXPECT_EQ(std::memcmp(b.data() + b.size() - 8, magic, 8), 0);
  EXPECT_EQ(b[8], 0x01);  // Header
  // Header: profile (String ""), library (String "pendant-record").
  EXPECT_EQ(le(b, 9, 8), 4U + 0U + 4U + 14U);
  EXPECT_EQ(le(b, 17, 4), 0U);
  EXPECT_EQ(le(b, 21, 4), 14U);
  EXPECT_EQ(std::string(b.begin() + 25, b.begin() + 39), "pendant-record");
}

TEST(McapWriter, FooterSummaryOffsetsAndCrcsFollowTheSpec) {
  for (bool compress : {false, true}) {
    const auto b = write_sample(compress);
    const std::size_t end = b.size() - 8;
    // Footer: opcode 0x02, length 20, summary_start u64, summary_offset_start u64, summary_crc u32.
    const std::size_t footer = end - 29;
    ASSERT_EQ(b[footer], 0x02);
    ASSERT_EQ(le(b, footer + 1, 8), 20U);
    const std::size_t summary_start = le(b, footer + 9, 8);
    const std::size_t offsets_start = le(b, footer + 17, 8);
    const auto summary_crc = static_cast<std::uint32_t>(le(b, footer + 25, 4));
    EXPECT_EQ(summary_crc, crc32(std::span(b).subspan(summary_start, footer + 25 - summary_start)));

    // Data section: everything from the magic to the Data End record, whose CRC covers it.
    const auto data = records(b, 8, summary_start);
    ASSERT_EQ(data.back().op, 0x0F);
    EXPECT_EQ(le(b, data.back().body, 4), crc32(std::span(b).subspan(0, data.back().at)));
    EXPECT_EQ(data[0].op, 0x01);
    EXPECT_EQ(data[1].op, 0x03);  // schema before every chunk
    EXPECT_EQ(data[2].op, 0x04);
    EXPECT_EQ(data[3].op, 0x04);
    EXPECT_EQ(data[4].op, 0x06);  // one chunk, then one message index per channel
    EXPECT_EQ(data[5].op, 0x07);
    EXPECT_EQ(data[6].op, 0x07);

    // Summary offsets: each group points at a run of records of its opcode.
    const auto offsets = records(b, offsets_start, footer);
    std::vector<std::uint8_t> groups;
    for (const auto& r : offsets) {
      ASSERT_EQ(r.op, 0x0E);
      const std::uint8_t group_op = b[r.body];
      const std::size_t start = le(b, r.body + 1, 8);
      const std::size_t length = le(b, r.body + 9, 8);
      for (const auto& g : records(b, start, start + length)) EXPECT_EQ(g.op, group_op);
      groups.push_back(group_op);
    }
    EXPECT_EQ(groups, (std::vector<std::uint8_t>{0x03, 0x04, 0x08, 0x0B}));

    const auto summary = records(b, summary_start, offsets_start);
    // Chunk Index -> the chunk record and its message indexes.
    const Record& ci = summary.at(3);
    ASSERT_EQ(ci.op, 0x08);
    EXPECT_EQ(le(b, ci.body, 8), 1000U);      // message_start_time
    EXPECT_EQ(le(b, ci.body + 8, 8), 1009U);  // message_end_time
    const std::size_t chunk_at = le(b, ci.body + 16, 8);
    EXPECT_EQ(chunk_at, data[4].at);
    EXPECT_EQ(le(b, ci.body + 24, 8), 9 + data[4].len);  // chunk_length: the whole record
    const std::size_t map_len = le(b, ci.body + 32, 4);
    ASSERT_EQ(map_len, 2U * (2 + 8));
    EXPECT_EQ(le(b, ci.body + 36, 2), 0U);
    EXPECT_EQ(le(b, ci.body + 38, 8), data[5].at);
    EXPECT_EQ(le(b, ci.body + 46, 2), 1U);
    EXPECT_EQ(le(b, ci.body + 48, 8), data[6].at);
    EXPECT_EQ(le(b, ci.body + 56, 8), data[7].at - data[5].at);  // message_index_length
    const std::size_t clen = le(b, ci.body + 64, 4);
    EXPECT_EQ(std::string(b.begin() + static_cast<long>(ci.body + 68),
                          b.begin() + static_cast<long>(ci.body + 68 + clen)),
              compress ? "zstd" : "");

    // Chunk: start, end, uncompressed_size, uncompressed_crc, compression, records (u64 + bytes).
    const std::size_t c = data[4].body;
    const std::size_t usize = le(b, c + 16, 8);
    const auto ucrc = static_cast<std::uint32_t>(le(b, c + 24, 4));
    const std::size_t comp_len = le(b, c + 28, 4);
    const std::size_t rec_len = le(b, c + 32 + comp_len, 8);
    std::vector<std::uint8_t> plain(usize);
    const std::uint8_t* rec = b.data() + c + 40 + comp_len;
    if (compress) {
      ASSERT_EQ(ZSTD_decompress(plain.data(), usize, rec, rec_len), usize);
    } else {
      ASSERT_EQ(rec_len, usize);
      std::memcpy(plain.data(), rec, usize);
    }
    EXPECT_EQ(ucrc, crc32(plain));
    // Message index of channel 1: (log_time, offset) pairs pointing at its Message records.
    const std::size_t mi = data[6].body;
    EXPECT_EQ(le(b, mi, 2), 1U);
    ASSERT_EQ(le(b, mi + 2, 4), 5U * 16U);
    for (std::size_t k = 0; k < 5; ++k) {
      const std::uint64_t t = le(b, mi + 6 + 16 * k, 8);
      const std::size_t off = le(b, mi + 14 + 16 * k, 8);
      ASSERT_EQ(plain.at(off), 0x05);
      // Message: channel_id u16, sequence u32, log_time u64, publish_time u64, data.
      EXPECT_EQ(le(plain, off + 9, 2), 1U);
      EXPECT_EQ(le(plain, off + 11, 4), 2 * k + 1);
      EXPECT_EQ(le(plain, off + 15, 8), t);
      EXPECT_EQ(t, 1000 + 2 * k + 1);
      EXPECT_EQ(le(plain, off + 23, 8), 500 + 2 * k + 1);
      EXPECT_EQ(le(plain, off + 1, 8), 2U + 4 + 8 + 8 + 12);
    }
    // Statistics: counts and times.
    const Record& st = summary.at(4);
    ASSERT_EQ(st.op, 0x0B);
    EXPECT_EQ(le(b, st.body, 8), 10U);      // message_count
    EXPECT_EQ(le(b, st.body + 8, 2), 1U);   // schema_count
    EXPECT_EQ(le(b, st.body + 10, 4), 2U);  // channel_count
    EXPECT_EQ(le(b, st.body + 22, 4), 1U);  // chunk_count
    EXPECT_EQ(le(b, st.body + 26, 8), 1000U);
    EXPECT_EQ(le(b, st.body + 34, 8), 1009U);
  }
}

TEST(McapWriter, ChunksCloseAtTheirSizeAndReadBack) {
  const auto b = write_sample(true, 100);  // ~43 B per message record: a chunk every 3
  std::vector<std::uint32_t> seqs;
  const auto r = read(b, [&](const ChannelInfo& c, const MessageView& m) {
    EXPECT_EQ(c.topic, m.sequence % 2 == 0 ? "a" : "b");
    EXPECT_EQ(m.log_time, 1000 + m.sequence);
    EXPECT_EQ(m.data.size(), 12U);
    seqs.push_back(m.sequence);
  });
  EXPECT_TRUE(r.complete) << r.error;
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(r.chunks, 4U);
  ASSERT_TRUE(r.statistics);
  EXPECT_EQ(r.statistics->chunk_count, 4U);
  EXPECT_EQ(r.statistics->channel_message_counts.at(1), 5U);
  EXPECT_EQ(seqs, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(r.channels.at(1).metadata.at("k"), "v");
}

TEST(McapReader, AFileCutAnywhereReadsItsCompleteChunksWithoutError) {
  const auto b = write_sample(true, 100);
  std::size_t last = 0;
  for (std::size_t n = 8; n < b.size(); ++n) {
    std::uint64_t count = 0;
    const auto r =
        read(std::span(b).first(n), [&](const ChannelInfo&, const MessageView&) { ++count; });
    ASSERT_EQ(r.error, "") << "cut at " << n;
    ASSERT_FALSE(r.complete);
    ASSERT_GE(count, last);  // more bytes never read fewer messages
    last = count;
  }
  EXPECT_EQ(last, 10U);
}

TEST(McapWriter, DefinitionsAfterTheFirstMessageAreRefused) {
  BufferSink sink;
  Writer w(sink, {});
  const std::string idl = "x";
  const auto s = w.add_schema("x", "omgidl", bytes(idl));
  const auto c = w.add_channel(s, "t", "cdr");
  EXPECT_THROW(w.add_channel(9, "u", "cdr"), std::invalid_argument);
  w.write_message(c, 0, 1, 1, bytes(idl));
  EXPECT_THROW(w.add_channel(s, "u", "cdr"), std::logic_error);
  EXPECT_THROW(w.write_message(7, 0, 1, 1, bytes(idl)), std::invalid_argument);
  w.close();
  EXPECT_THROW(w.write_message(c, 0, 1, 1, bytes(idl)), std::logic_error);
}

}  // namespace
}  // namespace pendant::mcap
