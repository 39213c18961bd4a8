// pendant::dds::RawReaders: readers that hand out a topic's samples as the serialized bytes that
// arrived (CDR with its 4-byte encapsulation header), not as decoded messages. For tools that keep
// or forward samples without interpreting them (pendant-record writes them into MCAP as they are).
//
//   pendant::dds::RawReaders raw(participant);
//   const auto i = raw.add(pendant::msg::Traits<pendant::msg::Attitude>::ops(),
//   "pendant/sensors/attitude", "sensor"); std::array<std::uint8_t, 4096> buf; while
//   (raw.wait(100ms) != pendant::dds::WaitResult::kStopped)
//     for (std::size_t r = 0; r < raw.size(); ++r)
//       while (const std::size_t n = raw.take(r, buf)) { if (n <= buf.size()) use(buf, n); }
//
// Cyclone DDS: dds_takecdr and the serdata's serialized form. Fast DDS: a TopicDataType of the same
// name and key that keeps the SerializedPayload instead of deserializing it. The participant used
// must not also have typed readers or writers of the same type (Fast DDS registers one type support
// per name). Same threading rules as the typed API: one thread per RawReaders; take() and wait()
// are noexcept; add() throws while configuring.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string_view>

#include "pendant/dds/dds.hpp"

namespace pendant::dds {

namespace detail {
class RawReadersBackend {
 public:
  virtual ~RawReadersBackend() = default;
  virtual std::size_t add(const msg::TypeOps& ops, std::string_view topic, std::string_view profile,
                          std::int32_t min_depth) = 0;
  virtual std::size_t size() const noexcept = 0;
  virtual WaitResult wait(std::chrono::nanoseconds timeout) noexcept = 0;
  virtual std::size_t take(std::size_t reader, std::span<std::uint8_t> out) noexcept = 0;
  virtual ReaderStatus status(std::size_t reader) noexcept = 0;
  virtual void stop() noexcept = 0;
};
}  // namespace detail

class RawReaders {
 public:
  /// Raw readers on `participant` (kept alive by this object). QoS profiles from `qos_dir`, empty:
  /// find_qos_dir(). @throws std::runtime_error when the profiles cannot be read.
  explicit RawReaders(Participant& participant, const std::filesystem::path& qos_dir = {});
  ~RawReaders();
  RawReaders(const RawReaders&) = delete;
  RawReaders& operator=(const RawReaders&) = delete;

  /// A reader of the type `ops` on `topic` with QoS profile `profile`, attached to this set's wait;
  /// returns its index (0, 1, ...). `min_depth`: a KEEP_LAST history of at least this many samples
  /// (history is not matched against writers: a deeper one only lets this reader fall further
  /// behind without losing samples). @throws std::invalid_argument for an unknown profile,
  /// std::runtime_error when the vendor refuses the reader.
  std::size_t add(const msg::TypeOps& ops, std::string_view topic, std::string_view profile,
                  std::int32_t min_depth = 0);
  std::size_t size() const noexcept;
  /// Blocks until a reader has data, stop() or the timeout.
  WaitResult wait(std::chrono::nanoseconds timeout) noexcept;
  /// Takes reader `reader`'s next sample with data into `out`. Returns its size in bytes
  /// (encapsulation header included), 0 when there is none. A sample larger than `out` is taken
  /// and dropped; its size is returned so the caller can count it (size > out.size()).
  std::size_t take(std::size_t reader, std::span<std::uint8_t> out) noexcept;
  ReaderStatus status(std::size_t reader) noexcept;
  /// Wakes wait() and makes it return kStopped from now on. Thread-safe.
  void stop() noexcept;

 private:
  std::unique_ptr<detail::RawReadersBackend> impl_;
};

}  // namespace pendant::dds
