#include "recording.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace pendant::record {

std::uint64_t header_timestamp(std::span<const std::uint8_t> cdr, int offset) noexcept {
  if (offset < 0 || cdr.size() < 4 + static_cast<std::size_t>(offset) + 8) return 0;
  const bool little = (cdr[1] & 0x01U) != 0;  // encapsulation id: 0x0001 CDR_LE, 0x0000 CDR_BE
  std::uint64_t v = 0;
  const std::size_t at = 4 + static_cast<std::size_t>(offset);
  for (std::size_t i = 0; i < 8; ++i) {
    const std::uint64_t b = cdr[at + i];
    v |= little ? b << (8 * i) : b << (8 * (7 - i));
  }
  return v;
}

class Recording::FileSink final : public mcap::Sink {
 public:
  explicit FileSink(const std::filesystem::path& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw std::runtime_error("pendant-record: cannot create " + path.string() + ": " +
                               std::strerror(errno));
  }
  ~FileSink() override {
    if (fd_ >= 0) ::close(fd_);
  }
  void write(std::span<const std::uint8_t> bytes) override {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0)
        throw std::runtime_error("pendant-record: writing " + path_.string() + ": " +
                                 std::strerror(errno));
      done += static_cast<std::size_t>(n);
    }
  }
  /// Starts writing the file's dirty pages to the device and returns without waiting (a blocking
  /// fdatasync here stalled the writer for seconds on a busy disk; SIGKILL loses nothing either
  /// way: the bytes are in the page cache once write() returned).
  void start_writeback() noexcept { ::sync_file_range(fd_, 0, 0, SYNC_FILE_RANGE_WRITE); }
  /// Waits until the file is on the device (when a file is finished).
  void sync() noexcept { ::fdatasync(fd_); }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

Recording::Recording(RecordingOptions options, std::vector<RecordedTopic> topics)
    : options_(std::move(options)),
      topics_(std::move(topics)),
      written_(topics_.size(), 0),
      sequence_(topics_.size(), 0) {
  if (!options_.out.parent_path().empty())
    std::filesystem::create_directories(options_.out.parent_path());
  open_next();
}

Recording::~Recording() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw; close() reported
  }
}

void Recording::open_next() {
  std::filesystem::path p = options_.out;
  if (!files_.empty()) {
    char suffix[16];
    std::snprintf(suffix, sizeof suffix, "-%03zu", files_.size());
    p = options_.out.parent_path() /
        (options_.out.stem().string() + suffix + options_.out.extension().string());
  }
  sink_ = std::make_unique<FileSink>(p);
  files_.push_back(p);
  mcap::Writer::Options o;
  o.library = "pendant-record";
  o.chunk_size = options_.chunk_size;
  o.zstd_level = options_.zstd_level;
  writer_ = std::make_unique<mcap::Writer>(*sink_, o);
  for (const auto& t : topics_) {
    const auto schema = writer_->add_schema(
        t.schema_name, "omgidl",
        {reinterpret_cast<const std::uint8_t*>(t.schema_idl.data()), t.schema_idl.size()});
    writer_->add_channel(schema, t.topic, "cdr", {{"qos_profile", std::string(t.profile)}});
  }
  file_start_ns_ = 0;
  chunk_open_since_ns_ = 0;
  if (options_.sync) sink_->start_writeback();
}

void Recording::finish_file() {
  if (!writer_) return;
  writer_->close();
  if (options_.sync) sink_->sync();
  bytes_done_ += writer_->bytes_written();
  writer_.reset();
  sink_.reset();
}

void Recording::write(std::uint16_t channel, std::uint64_t log_time,
                      std::span<const std::uint8_t> cdr) {
  if (!writer_) return;
  const bool size_full =
      options_.max_bytes > 0 &&
      writer_->bytes_written() + writer_->open_chunk_bytes() >= options_.max_bytes;
  const bool time_full = options_.max_duration_ns > 0 && file_start_ns_ != 0 &&
                         log_time - file_start_ns_ >= options_.max_duration_ns;
  if (size_full || time_full) {
    finish_file();
    open_next();
  }
  if (file_start_ns_ == 0) file_start_ns_ = log_time;
  std::uint64_t publish = header_timestamp(cdr, topics_[channel].header_timestamp_offset);
  if (publish == 0) publish = log_time;
  const std::uint32_t chunks_before = writer_->statistics().chunk_count;
  if (writer_->open_chunk_bytes() == 0) chunk_open_since_ns_ = log_time;
  writer_->write_message(channel, sequence_[channel]++, log_time, publish, cdr);
  ++written_[channel];
  if (writer_->statistics().chunk_count != chunks_before && options_.sync) sink_->start_writeback();
}

void Recording::tick(std::uint64_t now_ns) {
  if (!writer_ || writer_->open_chunk_bytes() == 0) return;
  if (now_ns - chunk_open_since_ns_ >= options_.flush_interval_ns) {
    writer_->flush_chunk();
    if (options_.sync) sink_->start_writeback();
  }
}

void Recording::close() {
  finish_file();
}

std::uint64_t Recording::bytes() const noexcept {
  return bytes_done_ + (writer_ ? writer_->bytes_written() : 0);
}

}  // namespace pendant::record
