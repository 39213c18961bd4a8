// pendant::dds: the one DDS API every Pendant service and plant_sim uses. Vendor-neutral: Cyclone
// DDS 0.10 and Fast DDS 2.9 are both built into every binary and chosen at run time.
//
// clang-format off
//   pendant::dds::StopOnSignal stop;                 // first in main(): SIGINT/SIGTERM -> stop
//   pendant::dds::ParticipantOptions opts;
//   pendant::dds::add_cli_options(app, opts);        // --dds, --domain (env PENDANT_DDS, PENDANT_DOMAIN)
//   CLI11_PARSE(app, argc, argv);
//   pendant::dds::Participant p(opts);
//   auto w = p.create_writer<pendant::msg::Attitude>("sensor");       // QoS profile by name
//   auto r = p.create_reader<pendant::msg::WrenchCommand>("command");
//   pendant::dds::WaitSet ws(p);
//   ws.attach(r);
//   stop.attach(ws);
//   pendant::msg::WrenchCommand cmd;
//   while (ws.wait(std::chrono::milliseconds(100)) != pendant::dds::WaitResult::kStopped) {
//     while (r.take(cmd)) { ... }                    // wake-ups may be spurious: take until false
//   }
// clang-format on
//
// Messages are the generated fixed-size types of idl/ (pendant::msg::*, see pendant/msg/all.hpp).
// QoS comes only from the profile files in deploy/dds/ (fastdds_profiles.xml, Fast DDS's native
// format; cyclonedds_profiles.xml, the same shape read by this library), found in $PENDANT_QOS_DIR,
// else <exe>/../share/pendant/dds, else the source tree's deploy/dds.
//
// Threading: one thread per writer, reader and wait set (the vendors' entities are thread-safe, the
// preallocated conversion sample is not). Real time: write(), take(), status() and WaitSet::wait()
// are noexcept and do not allocate in Pendant code (samples are converted into preallocated vendor
// samples). Creating participants, writers, readers and wait sets throws std::runtime_error /
// std::invalid_argument with a message that says what to do; that happens only while configuring.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "pendant/dds/security.hpp"
#include "pendant/msg/type_ops.hpp"

namespace CLI {
class App;
}

namespace pendant::dds {

enum class Vendor { kCycloneDds, kFastDds };

/// "cyclonedds" or "fastdds"; anything else throws std::invalid_argument listing the choices.
Vendor parse_vendor(std::string_view name);
std::string_view to_string(Vendor vendor) noexcept;
/// $PENDANT_DDS, default cyclonedds. Throws like parse_vendor.
Vendor vendor_from_env();
/// $PENDANT_DOMAIN, default 0. Throws std::invalid_argument unless an integer in 0..232.
std::uint32_t domain_from_env();
/// Where the QoS profile files are (see the file comment). Throws if none of the places has them.
std::filesystem::path find_qos_dir();

struct ParticipantOptions {
  Vendor vendor = Vendor::kCycloneDds;
  std::uint32_t domain = 0;
  std::string name = "pendant";   ///< participant name (shows up in vendor tools)
  std::filesystem::path qos_dir;  ///< empty: find_qos_dir()
  /// Fast DDS only: true (the default) UDPv4 only, no shared memory or data sharing; false the
  /// vendor's default transports (shared memory + UDPv4). UDP is the default because Fast DDS 2.9's
  /// shared-memory transport gives a new participant the port of one that exited shortly before,
  /// and the running ones then often do not hear it for tens of seconds (a restarted service, a
  /// `pendantctl` after another; runtime/dds/README.md). From PENDANT_FASTDDS_TRANSPORT=udp|shm.
  bool fastdds_udp_only = true;
  /// Fast DDS only: the one IPv4 address (dotted quad) whose interface UDP uses, for discovery and
  /// data alike; empty: every interface. Needs UDP only. Cyclone's counterpart is
  /// `<NetworkInterface address=...>` in CYCLONEDDS_URI. Used where a host talks to a guest over
  /// one link (the launcher's guest bus). From PENDANT_FASTDDS_INTERFACE.
  std::string fastdds_interface;
  /// DDS Security (pendant/dds/security.hpp): off unless a folder is given. From
  /// PENDANT_SECURITY_DIR and PENDANT_SECURITY_IDENTITY.
  SecurityOptions security;

  /// vendor, domain and transport from the environment (PENDANT_DDS, PENDANT_DOMAIN,
  /// PENDANT_FASTDDS_TRANSPORT, PENDANT_FASTDDS_INTERFACE); throws std::invalid_argument naming
  /// the variable and its bad value.
  static ParticipantOptions from_env(std::string name = "pendant");
};

/// Checks an IPv4 address in dotted-quad form ("10.231.1.2"). @throws std::invalid_argument
/// naming `what` (the variable or option) and the value.
void check_ipv4_address(std::string_view what, std::string_view address);

/// Adds `--dds cyclonedds|fastdds`, `--domain N`, `--fastdds-transport udp|shm` and
/// `--fastdds-interface ADDRESS` to `app`, each defaulting to its environment variable
/// (PENDANT_DDS, PENDANT_DOMAIN, PENDANT_FASTDDS_TRANSPORT, PENDANT_FASTDDS_INTERFACE), else to
/// `options`' value. Bad values are CLI11 validation errors. A program with a command line starts
/// from default options and this (not from_env, which throws before CLI11 can report).
void add_cli_options(CLI::App& app, ParticipantOptions& options);

/// Counts are totals since the entity was created.
struct WriterStatus {
  std::int32_t matched_readers = 0;
  std::uint32_t offered_deadline_missed = 0;
  std::uint32_t liveliness_lost = 0;
};

struct ReaderStatus {
  std::int32_t matched_writers = 0;
  std::uint32_t requested_deadline_missed = 0;
  std::int32_t alive_writers = 0;      ///< writers whose liveliness is currently asserted
  std::int32_t not_alive_writers = 0;  ///< matched writers whose lease expired
  std::uint32_t samples_lost = 0;
};

/// Per-writer settings that are not QoS profile material.
struct WriterOptions {
  /// Exclusive-ownership strength of this writer (the profile must have EXCLUSIVE ownership).
  std::optional<std::int32_t> ownership_strength;
};

namespace detail {
class WriterBackend {
 public:
  virtual ~WriterBackend() = default;
  virtual bool write(const void* neutral_sample) noexcept = 0;
  virtual bool assert_liveliness() noexcept = 0;
  virtual bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) noexcept = 0;
  virtual WriterStatus status() noexcept = 0;
};
class ReaderBackend {
 public:
  virtual ~ReaderBackend() = default;
  virtual bool take(void* neutral_sample) noexcept = 0;
  virtual ReaderStatus status() noexcept = 0;
  virtual void set_on_data_available(void (*callback)(void* context), void* context) = 0;
};
class WaitSetBackend;
class ParticipantBackend;
}  // namespace detail

/// Typed writer. Movable, not copyable. Keeps its participant alive.
template <msg::TopicType T>
class Writer {
 public:
  Writer() = default;
  explicit Writer(std::unique_ptr<detail::WriterBackend> impl) : impl_(std::move(impl)) {}
  /// Publishes one sample; false if the vendor refused it (counted by the caller, never thrown).
  bool write(const T& sample) noexcept { return impl_->write(&sample); }
  /// For MANUAL_BY_TOPIC liveliness when there is nothing to write (writing asserts it too).
  bool assert_liveliness() noexcept { return impl_->assert_liveliness(); }
  /// Blocks until every matched reliable reader acknowledged everything written (e.g. before a
  /// graceful exit); false on timeout. Blocking: not for the hot path.
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) noexcept {
    return impl_->wait_for_acknowledgments(timeout);
  }
  WriterStatus status() noexcept { return impl_->status(); }
  explicit operator bool() const noexcept { return impl_ != nullptr; }

 private:
  std::unique_ptr<detail::WriterBackend> impl_;
};

/// Typed reader. Movable, not copyable. Keeps its participant alive.
template <msg::TopicType T>
class Reader {
 public:
  Reader() = default;
  explicit Reader(std::unique_ptr<detail::ReaderBackend> impl) : impl_(std::move(impl)) {}
  /// Takes the next sample into `sample`; false when there is none (sample left unchanged).
  bool take(T& sample) noexcept { return impl_->take(&sample); }
  ReaderStatus status() noexcept { return impl_->status(); }
  /// Calls `callback(context)` on the vendor's thread that puts a sample into this reader (for a
  /// writer in another process: Cyclone's receive or delivery thread, Fast DDS's receive thread;
  /// for one in this process: the writer's thread), instead of a wait set waking another thread.
  /// It runs on the vendor's thread: short and non-blocking. Null clears it. Set while
  /// configuring. @throws std::runtime_error when the vendor refuses the listener.
  void on_data_available(void (*callback)(void* context), void* context) {
    impl_->set_on_data_available(callback, context);
  }
  explicit operator bool() const noexcept { return impl_ != nullptr; }
  detail::ReaderBackend& backend() noexcept { return *impl_; }

 private:
  std::unique_ptr<detail::ReaderBackend> impl_;
};

/// A domain participant of one vendor.
class Participant {
 public:
  /// Throws std::runtime_error when the participant cannot be created or the QoS files are
  /// missing or invalid (message says which file and what to do).
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(Participant&&) noexcept;
  Participant& operator=(Participant&&) noexcept;

  Vendor vendor() const noexcept;
  std::uint32_t domain() const noexcept;

  /// Writer on `topic` (default: the type's topic from its IDL) with QoS profile `profile`.
  /// Throws std::invalid_argument for an unknown profile (listing the known ones).
  template <msg::TopicType T>
  Writer<T> create_writer(std::string_view profile, const WriterOptions& options = {},
                          std::string_view topic = msg::Traits<T>::kTopicName) {
    return Writer<T>(create_writer_backend(msg::Traits<T>::ops(), topic, profile, options));
  }
  template <msg::TopicType T>
  Reader<T> create_reader(std::string_view profile,
                          std::string_view topic = msg::Traits<T>::kTopicName) {
    return Reader<T>(create_reader_backend(msg::Traits<T>::ops(), topic, profile));
  }

  detail::ParticipantBackend& backend() noexcept { return *impl_; }

 private:
  std::unique_ptr<detail::WriterBackend> create_writer_backend(const msg::TypeOps& ops,
                                                               std::string_view topic,
                                                               std::string_view profile,
                                                               const WriterOptions& options);
  std::unique_ptr<detail::ReaderBackend> create_reader_backend(const msg::TypeOps& ops,
                                                               std::string_view topic,
                                                               std::string_view profile);
  std::shared_ptr<detail::ParticipantBackend> impl_;
};

enum class WaitResult {
  kData,     ///< at least one attached reader has a sample
  kTimeout,  ///< nothing within the timeout
  kStopped,  ///< stop() was called (also from the signal thread of StopOnSignal)
};

/// Waits on several readers of one participant plus a stop condition.
class WaitSet {
 public:
  explicit WaitSet(Participant& participant);
  ~WaitSet();
  WaitSet(const WaitSet&) = delete;
  WaitSet& operator=(const WaitSet&) = delete;

  template <msg::TopicType T>
  void attach(Reader<T>& reader) {
    attach_backend(reader.backend());
  }
  /// Blocks until data, stop() or the timeout. Once stopped, always returns kStopped.
  WaitResult wait(std::chrono::nanoseconds timeout) noexcept;
  /// Wakes every wait() and makes the next ones return kStopped. Thread-safe; not
  /// async-signal-safe (use StopOnSignal for signals).
  void stop() noexcept;
  bool stopped() const noexcept;

 private:
  void attach_backend(detail::ReaderBackend& reader);
  std::unique_ptr<detail::WaitSetBackend> impl_;
};

/// Turns SIGINT/SIGTERM into WaitSet::stop(). The constructor blocks both signals in the calling
/// thread, so create it first in main(), before any participant: every thread started later
/// (including the vendors') inherits the mask. A small thread of its own waits for them with
/// sigwait() and then stops every attached wait set.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

  /// `waitset` must outlive this object or be detached (detach, or destroying this object) first.
  void attach(WaitSet& waitset);
  /// Stops stopping `waitset` (before it is destroyed: a signal after that would reach freed
  /// memory). Not attached: nothing happens.
  void detach(WaitSet& waitset);
  /// True once SIGINT or SIGTERM arrived.
  bool requested() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pendant::dds
