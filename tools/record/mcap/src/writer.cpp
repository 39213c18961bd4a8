#include "pendant/mcap/writer.hpp"

#include <zstd.h>

#include <array>
#include <stdexcept>

#include "bytes.hpp"

namespace pendant::mcap {

using detail::Out;

namespace {
constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();
}  // namespace

std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes) noexcept {
  std::uint32_t c = crc ^ 0xFFFFFFFFU;
  for (const std::uint8_t b : bytes) c = kCrcTable[(c ^ b) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

Writer::Writer(Sink& sink, Options options) : sink_(sink), options_(std::move(options)) {
  if (options_.chunk_size == 0) throw std::invalid_argument("mcap::Writer: chunk_size must be > 0");
  chunk_.reserve(options_.chunk_size + 4096);
  emit(kMagic, true);
  std::vector<std::uint8_t> body;
  Out o(body);
  o.str(options_.profile);
  o.str(options_.library);
  emit_record(Op::kHeader, body, true);
}

void Writer::emit(std::span<const std::uint8_t> bytes, bool data_section) {
  sink_.write(bytes);
  offset_ += bytes.size();
  if (data_section) data_crc_ = crc32_update(data_crc_, bytes);
}

void Writer::emit_record(Op op, const std::vector<std::uint8_t>& body, bool data_section) {
  std::vector<std::uint8_t> head;
  Out o(head);
  o.u8(static_cast<std::uint8_t>(op));
  o.u64(body.size());
  emit(head, data_section);
  emit(body, data_section);
}

void Writer::check_open(const char* what) const {
  if (closed_) throw std::logic_error(std::string("mcap::Writer::") + what + " after close()");
}

std::vector<std::uint8_t> Writer::schema_body(const SchemaRec& s) {
  std::vector<std::uint8_t> b;
  Out o(b);
  o.u16(s.id);
  o.str(s.name);
  o.str(s.encoding);
  o.bytes32(s.data);
  return b;
}

std::vector<std::uint8_t> Writer::channel_body(const ChannelRec& c) {
  std::vector<std::uint8_t> b;
  Out o(b);
  o.u16(c.id);
  o.u16(c.schema_id);
  o.str(c.topic);
  o.str(c.encoding);
  const std::size_t at = o.begin_len32();
  for (const auto& [k, v] : c.metadata) {
    o.str(k);
    o.str(v);
  }
  o.end_len32(at);
  return b;
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding,
                                 std::span<const std::uint8_t> data) {
  check_open("add_schema");
  if (!chunk_indexes_.empty() || !chunk_.empty())
    throw std::logic_error("mcap::Writer::add_schema after the first message");
  SchemaRec s{static_cast<std::uint16_t>(schemas_.size() + 1),
              std::string(name),
              std::string(encoding),
              {data.begin(), data.end()}};
  emit_record(Op::kSchema, schema_body(s), true);
  schemas_.push_back(std::move(s));
  stats_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic,
                                  std::string_view message_encoding,
                                  const std::map<std::string, std::string>& metadata) {
  check_open("add_channel");
  if (!chunk_indexes_.empty() || !chunk_.empty())
    throw std::logic_error("mcap::Writer::add_channel after the first message");
  if (schema_id == 0 || schema_id > schemas_.size())
    throw std::invalid_argument("mcap::Writer::add_channel: unknown schema id " +
                                std::to_string(schema_id));
  ChannelRec c{static_cast<std::uint16_t>(channels_.size()), schema_id, std::string(topic),
               std::string(message_encoding), metadata};
  emit_record(Op::kChannel, channel_body(c), true);
  channels_.push_back(std::move(c));
  chunk_index_entries_.emplace_back();
  stats_.channel_count = static_cast<std::uint32_t>(channels_.size());
  stats_.channel_message_counts[channels_.back().id] = 0;
  return channels_.back().id;
}

void Writer::write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                           std::uint64_t publish_time, std::span<const std::uint8_t> data) {
  check_open("write_message");
  if (channel_id >= channels_.size())
    throw std::invalid_argument("mcap::Writer::write_message: unknown channel id " +
                                std::to_string(channel_id));
  if (chunk_.empty()) {
    chunk_start_time_ = log_time;
    chunk_end_time_ = log_time;
  }
  chunk_start_time_ = std::min(chunk_start_time_, log_time);
  chunk_end_time_ = std::max(chunk_end_time_, log_time);
  chunk_index_entries_[channel_id].emplace_back(log_time, chunk_.size());
  Out o(chunk_);
  o.u8(static_cast<std::uint8_t>(Op::kMessage));
  o.u64(2 + 4 + 8 + 8 + data.size());
  o.u16(channel_id);
  o.u32(sequence);
  o.u64(log_time);
  o.u64(publish_time);
  o.raw(data);
  if (stats_.message_count == 0) {
    stats_.message_start_time = log_time;
    stats_.message_end_time = log_time;
  }
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  stats_.message_start_time = std::min(stats_.message_start_time, log_time);
  stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  if (chunk_.size() >= options_.chunk_size) flush_chunk();
}

void Writer::flush_chunk() {
  if (closed_ || chunk_.empty()) return;
  const std::string compression = options_.compress ? "zstd" : "";
  std::span<const std::uint8_t> records = chunk_;
  if (options_.compress) {
    compressed_.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(compressed_.data(), compressed_.size(), chunk_.data(),
                                        chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n) != 0U)
      throw std::runtime_error(std::string("mcap::Writer: zstd: ") + ZSTD_getErrorName(n));
    records = std::span<const std::uint8_t>(compressed_.data(), n);
  }
  std::vector<std::uint8_t> head;
  Out o(head);
  o.u64(chunk_start_time_);
  o.u64(chunk_end_time_);
  o.u64(chunk_.size());
  o.u32(crc32(chunk_));
  o.str(compression);
  o.u64(records.size());
  ChunkIndex ci{};
  ci.start_time = chunk_start_time_;
  ci.end_time = chunk_end_time_;
  ci.chunk_start = offset_;
  ci.compressed_size = records.size();
  ci.uncompressed_size = chunk_.size();
  std::vector<std::uint8_t> rec_head;
  Out r(rec_head);
  r.u8(static_cast<std::uint8_t>(Op::kChunk));
  r.u64(head.size() + records.size());
  emit(rec_head, true);
  emit(head, true);
  emit(records, true);
  ci.chunk_length = offset_ - ci.chunk_start;
  // Message indexes, one per channel with messages in this chunk (spec: after their chunk).
  const std::uint64_t index_start = offset_;
  std::vector<std::uint8_t> body;
  for (std::size_t ch = 0; ch < chunk_index_entries_.size(); ++ch) {
    auto& entries = chunk_index_entries_[ch];
    if (entries.empty()) continue;
    body.clear();
    Out b(body);
    b.u16(static_cast<std::uint16_t>(ch));
    b.u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      b.u64(t);
      b.u64(off);
    }
    ci.index_offsets.emplace_back(static_cast<std::uint16_t>(ch), offset_);
    emit_record(Op::kMessageIndex, body, true);
    entries.clear();
  }
  ci.index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunk_count;
  chunk_.clear();
}

void Writer::close() {
  if (closed_) return;
  flush_chunk();
  {
    std::vector<std::uint8_t> body;
    Out o(body);
    o.u32(data_crc_);
    emit_record(Op::kDataEnd, body, true);
  }
  // Summary section: groups of one opcode each, each group's place in a Summary Offset record.
  const std::uint64_t summary_start = offset_;
  std::uint32_t summary_crc = 0;
  auto summary_record = [&](Op op, const std::vector<std::uint8_t>& body) {
    std::vector<std::uint8_t> rec;
    Out o(rec);
    o.u8(static_cast<std::uint8_t>(op));
    o.u64(body.size());
    o.raw(body);
    summary_crc = crc32_update(summary_crc, rec);
    emit(rec, false);
  };
  struct Group {
    Op op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](Op op, auto&& write_all) {
    const std::uint64_t start = offset_;
    write_all();
    if (offset_ > start) groups.push_back({op, start, offset_ - start});
  };
  group(Op::kSchema, [&] {
    for (const auto& s : schemas_) summary_record(Op::kSchema, schema_body(s));
  });
  group(Op::kChannel, [&] {
    for (const auto& c : channels_) summary_record(Op::kChannel, channel_body(c));
  });
  group(Op::kChunkIndex, [&] {
    for (const auto& ci : chunk_indexes_) {
      std::vector<std::uint8_t> b;
      Out o(b);
      o.u64(ci.start_time);
      o.u64(ci.end_time);
      o.u64(ci.chunk_start);
      o.u64(ci.chunk_length);
      const std::size_t at = o.begin_len32();
      for (const auto& [ch, off] : ci.index_offsets) {
        o.u16(ch);
        o.u64(off);
      }
      o.end_len32(at);
      o.u64(ci.index_length);
      o.str(options_.compress ? "zstd" : "");
      o.u64(ci.compressed_size);
      o.u64(ci.uncompressed_size);
      summary_record(Op::kChunkIndex, b);
    }
  });
  group(Op::kStatistics, [&] {
    std::vector<std::uint8_t> b;
    Out o(b);
    o.u64(stats_.message_count);
    o.u16(stats_.schema_count);
    o.u32(stats_.channel_count);
    o.u32(0);  // attachment_count
    o.u32(0);  // metadata_count
    o.u32(stats_.chunk_count);
    o.u64(stats_.message_start_time);
    o.u64(stats_.message_end_time);
    const std::size_t at = o.begin_len32();
    for (const auto& [ch, n] : stats_.channel_message_counts) {
      o.u16(ch);
      o.u64(n);
    }
    o.end_len32(at);
    summary_record(Op::kStatistics, b);
  });
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) {
    std::vector<std::uint8_t> b;
    Out o(b);
    o.u8(static_cast<std::uint8_t>(g.op));
    o.u64(g.start);
    o.u64(g.length);
    summary_record(Op::kSummaryOffset, b);
  }
  // Footer: the summary CRC covers the summary, the offsets and the footer up to its last field.
  std::vector<std::uint8_t> footer;
  Out f(footer);
  f.u8(static_cast<std::uint8_t>(Op::kFooter));
  f.u64(8 + 8 + 4);
  f.u64(summary_start);
  f.u64(summary_offset_start);
  summary_crc = crc32_update(summary_crc, footer);
  f.u32(summary_crc);
  emit(footer, false);
  emit(kMagic, false);
  closed_ = true;
}

}  // namespace pendant::mcap
