// The recorder's halves apart from DDS: a bounded single-producer/single-consumer queue of received
// samples (the DDS thread pushes, never blocks, counts what did not fit) and Recording, which
// writes the samples into MCAP files with rotation (the writer thread owns it).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "pendant/mcap/writer.hpp"
#include "topics.hpp"

namespace pendant::record {

/// Fixed-size slots, allocated once: the recorder's memory does not grow with the data rate.
class SampleQueue {
 public:
  static constexpr std::size_t kSlotBytes = 2048;  ///< > every Pendant type's serialized size
  struct Slot {
    std::uint16_t channel = 0;
    std::uint32_t size = 0;
    std::uint64_t log_time = 0;
    std::array<std::uint8_t, kSlotBytes> data{};
  };
  explicit SampleQueue(std::size_t slots) : slots_(slots + 1) {}
  /// The slot to fill, or nullptr when full. Producer only.
  Slot* begin_push() noexcept {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    const std::size_t next = (h + 1) % slots_.size();
    if (next == tail_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[h];
  }
  void commit_push() noexcept {
    head_.store((head_.load(std::memory_order_relaxed) + 1) % slots_.size(),
                std::memory_order_release);
  }
  /// The oldest slot, or nullptr when empty. Consumer only.
  const Slot* front() noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[t];
  }
  void pop() noexcept {
    tail_.store((tail_.load(std::memory_order_relaxed) + 1) % slots_.size(),
                std::memory_order_release);
  }
  std::size_t capacity() const noexcept { return slots_.size() - 1; }

 private:
  std::vector<Slot> slots_;
  std::atomic<std::size_t> head_{0};
  std::atomic<std::size_t> tail_{0};
};

/// header.timestamp read from a sample's CDR (encapsulation header: CDR_BE 0x0000 / CDR_LE 0x0001,
/// then the XCDR1 body); 0 when offset < 0 or the sample is too short.
std::uint64_t header_timestamp(std::span<const std::uint8_t> cdr, int offset) noexcept;

struct RecordingOptions {
  std::filesystem::path out;            ///< first file; later ones <stem>-001<ext>, ...
  std::uint64_t max_bytes = 0;          ///< rotate when a file reaches this size; 0: never
  std::uint64_t max_duration_ns = 0;    ///< rotate after this much log time; 0: never
  std::size_t chunk_size = 256 * 1024;  ///< uncompressed bytes per chunk
  std::uint64_t flush_interval_ns = 500'000'000;  ///< a chunk is closed at most this old
  bool sync = true;                               ///< fdatasync after every chunk (power loss)
  int zstd_level = 3;
};

class Recording {
 public:
  /// Opens the first file. @throws std::runtime_error naming the file when it cannot be created.
  Recording(RecordingOptions options, std::vector<RecordedTopic> topics);
  ~Recording();
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;

  void write(std::uint16_t channel, std::uint64_t log_time, std::span<const std::uint8_t> cdr);
  /// Closes the open chunk when it is older than flush_interval (call it also when idle).
  void tick(std::uint64_t now_ns);
  /// Finishes the current file (summary, footer).
  void close();

  const std::vector<std::filesystem::path>& files() const noexcept { return files_; }
  /// Messages written per channel, over all files.
  const std::vector<std::uint64_t>& written() const noexcept { return written_; }
  std::uint64_t bytes() const noexcept;

 private:
  class FileSink;
  void open_next();
  void finish_file();
  RecordingOptions options_;
  std::vector<RecordedTopic> topics_;
  std::vector<std::filesystem::path> files_;
  std::unique_ptr<FileSink> sink_;
  std::unique_ptr<mcap::Writer> writer_;
  std::vector<std::uint64_t> written_;
  std::vector<std::uint32_t> sequence_;
  std::uint64_t file_start_ns_ = 0;
  std::uint64_t chunk_open_since_ns_ = 0;
  std::uint64_t bytes_done_ = 0;  ///< bytes of the files already finished
};

}  // namespace pendant::record
