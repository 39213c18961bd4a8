// pendant::mcap::Writer: an MCAP writer (https://mcap.dev/spec, major version 0) written from the
// specification. A pure library: it produces bytes into a Sink and does no I/O of its own.
//
// File layout it writes:
//   Magic Header Schema* Channel* (Chunk MessageIndex*)* DataEnd
//   [Summary: Schema* Channel* ChunkIndex* Statistics] [SummaryOffset*] Footer Magic
// Schemas and channels go into the data section before the first chunk (outside chunks), so every
// chunk is readable on its own and a file cut short after any complete chunk (SIGKILL, power loss)
// still has every definition its messages refer to. Chunks are zstd-compressed (libzstd) and closed
// when their uncompressed records reach Options::chunk_size or on flush_chunk(); a chunk's message
// indexes follow it. close() writes the summary so that readers seek instead of scanning.
//
// Memory is bounded: one chunk of records (<= chunk_size plus one message), its compressed copy,
// one message-index list per channel, and one chunk index per closed chunk (about 100 B each, in
// the summary; rotate files to bound it over a long run).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace pendant::mcap {

/// Where the writer's bytes go (a file, a buffer). write() gets every byte exactly once, in order.
class Sink {
 public:
  virtual ~Sink() = default;
  virtual void write(std::span<const std::uint8_t> bytes) = 0;
};

/// A Sink that appends to a vector (tests, in-memory use).
class BufferSink final : public Sink {
 public:
  void write(std::span<const std::uint8_t> bytes) override {
    if (bytes.empty()) return;
    const std::size_t at = data.size();
    data.resize(at + bytes.size());
    std::memcpy(data.data() + at, bytes.data(), bytes.size());
  }
  std::vector<std::uint8_t> data;
};

/// CRC-32 (ISO-HDLC, the zlib/PNG one: reflected polynomial 0xEDB88320, init and xor-out
/// 0xFFFFFFFF) as MCAP uses it. crc32_update continues `crc` (the value returned so far).
std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes) noexcept;
inline std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept {
  return crc32_update(0, bytes);
}

/// Record opcodes (spec: "Records").
enum class Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;  ///< 0 when there are no messages
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

class Writer {
 public:
  struct Options {
    std::string profile;                     ///< Header.profile ("" : none of the well-known ones)
    std::string library = "pendant-record";  ///< Header.library
    std::size_t chunk_size = 1 << 20;        ///< uncompressed bytes that close a chunk
    bool compress = true;                    ///< zstd; false: chunks with compression ""
    int zstd_level = 3;
  };

  /// Writes the magic and the Header record. @throws std::invalid_argument on chunk_size 0.
  Writer(Sink& sink, Options options);
  ~Writer() = default;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Writes a Schema record (data section, outside chunks) and returns its id (1, 2, ...).
  /// @throws std::logic_error after close() or once a chunk was written (definitions come first).
  std::uint16_t add_schema(std::string_view name, std::string_view encoding,
                           std::span<const std::uint8_t> data);
  /// Writes a Channel record and returns its id (0, 1, ...). @throws like add_schema, and
  /// std::invalid_argument for an unknown schema id.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata = {});

  /// Appends a Message record to the open chunk; closes the chunk when it reaches chunk_size.
  /// @throws std::invalid_argument for an unknown channel, std::logic_error after close().
  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                     std::uint64_t publish_time, std::span<const std::uint8_t> data);
  /// Closes the open chunk (if it holds a message) and hands it and its message indexes to the
  /// sink: after this, everything written so far is readable from the sink's bytes.
  void flush_chunk();
  /// flush_chunk, DataEnd, the summary, the summary offsets, the Footer and the magic. Idempotent.
  void close();

  const Statistics& statistics() const noexcept { return stats_; }
  /// Bytes handed to the sink so far.
  std::uint64_t bytes_written() const noexcept { return offset_; }
  /// Uncompressed bytes in the open chunk.
  std::size_t open_chunk_bytes() const noexcept { return chunk_.size(); }
  bool closed() const noexcept { return closed_; }

 private:
  struct ChunkIndex {
    std::uint64_t start_time, end_time, chunk_start, chunk_length;
    std::vector<std::pair<std::uint16_t, std::uint64_t>> index_offsets;
    std::uint64_t index_length, compressed_size, uncompressed_size;
  };
  struct SchemaRec {
    std::uint16_t id;
    std::string name, encoding;
    std::vector<std::uint8_t> data;
  };
  struct ChannelRec {
    std::uint16_t id, schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
  };

  void emit(std::span<const std::uint8_t> bytes, bool data_section);
  void emit_record(Op op, const std::vector<std::uint8_t>& body, bool data_section);
  static std::vector<std::uint8_t> schema_body(const SchemaRec& s);
  static std::vector<std::uint8_t> channel_body(const ChannelRec& c);
  void check_open(const char* what) const;

  Sink& sink_;
  Options options_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  bool closed_ = false;
  std::vector<SchemaRec> schemas_;
  std::vector<ChannelRec> channels_;
  Statistics stats_;
  // Open chunk: its records, time range and per-channel (log_time, offset-in-chunk) lists.
  std::vector<std::uint8_t> chunk_;
  std::vector<std::uint8_t> compressed_;
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_entries_;
  std::vector<ChunkIndex> chunk_indexes_;
};

}  // namespace pendant::mcap
