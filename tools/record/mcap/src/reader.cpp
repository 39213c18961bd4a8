#include "pendant/mcap/reader.hpp"

#include <zstd.h>

#include <cstring>
#include <vector>

#include "bytes.hpp"

namespace pendant::mcap {

using detail::In;

namespace {

struct Scanner {
  ReadResult& r;
  const MessageCallback& cb;
  std::vector<std::uint8_t> buffer;

  /// Parses one record body; false stops reading (error set).
  bool record(Op op, std::span<const std::uint8_t> body, bool in_chunk) {
    In in(body);
    switch (op) {
      case Op::kHeader: {
        r.profile = std::string(in.str());
        r.library = std::string(in.str());
        break;
      }
      case Op::kSchema: {
        SchemaInfo s;
        s.id = in.u16();
        s.name = std::string(in.str());
        s.encoding = std::string(in.str());
        auto d = in.take(in.u32());
        s.data.assign(reinterpret_cast<const char*>(d.data()), d.size());
        if (in.ok()) r.schemas[s.id] = std::move(s);
        break;
      }
      case Op::kChannel: {
        ChannelInfo c;
        c.id = in.u16();
        c.schema_id = in.u16();
        c.topic = std::string(in.str());
        c.message_encoding = std::string(in.str());
        In m(in.take(in.u32()));
        while (m.ok() && m.left() > 0) {
          std::string k(m.str());
          c.metadata[k] = std::string(m.str());
        }
        if (in.ok()) r.channels[c.id] = std::move(c);
        break;
      }
      case Op::kMessage: {
        MessageView m;
        m.channel_id = in.u16();
        m.sequence = in.u32();
        m.log_time = in.u64();
        m.publish_time = in.u64();
        m.data = in.rest();
        if (!in.ok()) break;
        auto it = r.channels.find(m.channel_id);
        if (it == r.channels.end()) {
          r.error = "message on unknown channel " + std::to_string(m.channel_id);
          return false;
        }
        ++r.messages;
        if (cb) cb(it->second, m);
        break;
      }
      case Op::kChunk: {
        if (in_chunk) {
          r.error = "chunk inside a chunk";
          return false;
        }
        in.u64();
        in.u64();
        const std::uint64_t size = in.u64();
        const std::uint32_t crc = in.u32();
        const std::string compression(in.str());
        auto records = in.take(in.u64());
        if (!in.ok()) {
          r.error = "chunk record shorter than its fields";
          return false;
        }
        std::span<const std::uint8_t> plain = records;
        if (compression == "zstd") {
          buffer.resize(static_cast<std::size_t>(size));
          const std::size_t n =
              ZSTD_decompress(buffer.data(), buffer.size(), records.data(), records.size());
          if (ZSTD_isError(n) != 0U || n != size) {
            r.error = "chunk: zstd decompression failed";
            return false;
          }
          plain = buffer;
        } else if (!compression.empty()) {
          r.error = "chunk: unsupported compression '" + compression + "'";
          return false;
        }
        if (crc != 0 && crc32(plain) != crc) {
          r.error = "chunk: CRC mismatch";
          return false;
        }
        ++r.chunks;
        // Copy: records() may reuse the buffer for nothing else, but keep it simple and safe.
        const std::vector<std::uint8_t> copy(plain.begin(), plain.end());
        In c(copy);
        while (c.left() > 0) {
          const auto sub = static_cast<Op>(c.u8());
          auto sub_body = c.take(c.u64());
          if (!c.ok()) {
            r.error = "chunk: truncated record inside";
            return false;
          }
          if (!record(sub, sub_body, true)) return false;
        }
        break;
      }
      case Op::kStatistics: {
        Statistics s;
        s.message_count = in.u64();
        s.schema_count = in.u16();
        s.channel_count = in.u32();
        in.u32();
        in.u32();
        s.chunk_count = in.u32();
        s.message_start_time = in.u64();
        s.message_end_time = in.u64();
        In m(in.take(in.u32()));
        while (m.ok() && m.left() > 0) {
          const std::uint16_t ch = m.u16();
          s.channel_message_counts[ch] = m.u64();
        }
        if (in.ok()) r.statistics = s;
        break;
      }
      default:
        break;  // indexes, attachments, metadata: not needed for a sequential read
    }
    return true;
  }
};

}  // namespace

ReadResult read(std::span<const std::uint8_t> file, const MessageCallback& on_message) {
  ReadResult r;
  if (file.size() < 8 || std::memcmp(file.data(), kMagic, 8) != 0) {
    r.error = "not an MCAP file (no leading magic)";
    return r;
  }
  Scanner s{r, on_message, {}};
  In in(file.subspan(8));
  bool summary = false;
  while (in.left() > 0) {
    if (in.left() < 9) {
      r.truncated = true;
      return r;
    }
    const auto op = static_cast<Op>(in.u8());
    const std::uint64_t len = in.u64();
    if (len > in.left()) {
      r.truncated = true;
      return r;
    }
    auto body = in.take(len);
    if (op == Op::kDataEnd) summary = true;
    if (op == Op::kFooter) {
      r.complete = in.left() == 8 && std::memcmp(file.data() + file.size() - 8, kMagic, 8) == 0;
      if (!r.complete) r.truncated = in.left() < 8;
      return r;
    }
    // In the summary, schemas and channels repeat the data section's: only statistics are new.
    if (summary && op != Op::kStatistics) continue;
    if (!s.record(op, body, false)) return r;
  }
  r.truncated = true;
  return r;
}

}  // namespace pendant::mcap
