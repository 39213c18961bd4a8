// Vendor selection, options, and the vendor-neutral front of pendant::dds.
#include "pendant/dds/dds.hpp"

#include <arpa/inet.h>
#include <pthread.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "backend.hpp"

#ifndef PENDANT_SOURCE_QOS_DIR
#error "PENDANT_SOURCE_QOS_DIR must be defined by the build (the source tree's deploy/dds)"
#endif

namespace pendant::dds {

Vendor parse_vendor(std::string_view name) {
  if (name == "cyclonedds") return Vendor::kCycloneDds;
  if (name == "fastdds") return Vendor::kFastDds;
  throw std::invalid_argument("unknown DDS vendor '" + std::string(name) +
                              "': choose cyclonedds or fastdds (PENDANT_DDS or --dds)");
}

std::string_view to_string(Vendor vendor) noexcept {
  return vendor == Vendor::kFastDds ? "fastdds" : "cyclonedds";
}

Vendor vendor_from_env() {
  const char* v = std::getenv("PENDANT_DDS");
  return (v && *v) ? parse_vendor(v) : Vendor::kCycloneDds;
}

std::uint32_t domain_from_env() {
  const char* v = std::getenv("PENDANT_DOMAIN");
  if (!v || !*v) return 0;
  const std::string_view s(v);
  std::uint32_t d = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), d);
  // 232 is the largest domain id whose RTPS ports still fit in 16 bits (7400 + 250 * id + ...).
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || d > 232) {
    throw std::invalid_argument("PENDANT_DOMAIN: '" + std::string(s) +
                                "': expected an integer domain id in 0..232");
  }
  return d;
}

ParticipantOptions ParticipantOptions::from_env(std::string name) {
  ParticipantOptions o;
  o.vendor = vendor_from_env();
  o.domain = domain_from_env();
  o.name = std::move(name);
  const char* t = std::getenv("PENDANT_FASTDDS_TRANSPORT");
  const std::string_view transport = t ? t : "";
  if (transport == "shm") {
    o.fastdds_udp_only = false;
  } else if (!transport.empty() && transport != "udp") {
    throw std::invalid_argument("PENDANT_FASTDDS_TRANSPORT: '" + std::string(transport) +
                                "': expected udp or shm");
  }
  if (const char* i = std::getenv("PENDANT_FASTDDS_INTERFACE"); i && *i) {
    check_ipv4_address("PENDANT_FASTDDS_INTERFACE", i);
    o.fastdds_interface = i;  // with shm the participant refuses it (fastdds_backend.cpp)
  }
  o.security = SecurityOptions::from_env();
  return o;
}

void check_ipv4_address(std::string_view what, std::string_view address) {
  // inet_pton's AF_INET form is exactly four decimal octets 0..255: no names (they would need a
  // resolver while configuring, and the interface is meant to be exact), no shorthand.
  const std::string text(address);
  in_addr parsed{};
  if (::inet_pton(AF_INET, text.c_str(), &parsed) != 1) {
    throw std::invalid_argument(std::string(what) + ": '" + text +
                                "': expected an IPv4 address like 10.231.1.2");
  }
}

void add_cli_options(CLI::App& app, ParticipantOptions& options) {
  // envname: the environment variable is the default, the flag overrides; a bad value from either
  // is a CLI11 validation error (usage message, exit code), never an uncaught exception.
  app.add_option_function<std::string>(
         "--dds",
         [&options](const std::string& v) {
           try {
             options.vendor = parse_vendor(v);
           } catch (const std::invalid_argument& e) {
             throw CLI::ValidationError("--dds", e.what());
           }
         },
         "DDS vendor: cyclonedds or fastdds")
      ->envname("PENDANT_DDS")
      ->default_str(std::string(to_string(options.vendor)));
  app.add_option("--domain", options.domain, "DDS domain id")
      ->envname("PENDANT_DOMAIN")
      ->check(CLI::Range(0U, 232U))
      ->capture_default_str();
  app.add_option_function<std::string>(
         "--fastdds-transport",
         [&options](const std::string& v) { options.fastdds_udp_only = v == "udp"; },
         "Fast DDS transports: udp (UDPv4 only) or shm (the vendor's default: shared memory + "
         "UDPv4)")
      ->envname("PENDANT_FASTDDS_TRANSPORT")
      ->check(CLI::IsMember({"udp", "shm"}))
      ->default_str(options.fastdds_udp_only ? "udp" : "shm");
  app.add_option_function<std::string>(
         "--fastdds-interface",
         [&options](const std::string& v) {
           try {
             check_ipv4_address("address", v);  // CLI11 prefixes the option
           } catch (const std::invalid_argument& e) {
             throw CLI::ValidationError("--fastdds-interface", e.what());
           }
           options.fastdds_interface = v;
         },
         "Fast DDS: the IPv4 address of the one interface UDP uses (default: all)")
      ->envname("PENDANT_FASTDDS_INTERFACE");
  add_security_cli_options(app, options.security);
}

namespace {
bool has_profiles(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::exists(dir / detail::kFastDdsProfiles, ec) &&
         std::filesystem::exists(dir / detail::kCycloneProfiles, ec);
}
}  // namespace

std::filesystem::path find_qos_dir() {
  if (const char* env = std::getenv("PENDANT_QOS_DIR"); env && *env) {
    if (!has_profiles(env)) {
      throw std::runtime_error(std::string("PENDANT_QOS_DIR: '") + env + "': does not hold " +
                               std::string(detail::kFastDdsProfiles) + " and " +
                               std::string(detail::kCycloneProfiles) +
                               "; point it at deploy/dds or unset it");
    }
    return env;
  }
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share" / "pendant" / "dds";
    if (has_profiles(installed)) return installed;
  }
  if (has_profiles(PENDANT_SOURCE_QOS_DIR)) return PENDANT_SOURCE_QOS_DIR;
  throw std::runtime_error(
      "no QoS profile files found (looked in $PENDANT_QOS_DIR, <exe>/../share/pendant/dds and " +
      std::string(PENDANT_SOURCE_QOS_DIR) + "); set PENDANT_QOS_DIR to the folder with " +
      std::string(detail::kFastDdsProfiles) + " and " + std::string(detail::kCycloneProfiles));
}

// ---- Participant ----

Participant::Participant(const ParticipantOptions& options) {
  const auto dir = options.qos_dir.empty() ? find_qos_dir() : options.qos_dir;
  impl_ = options.vendor == Vendor::kFastDds ? detail::make_fastdds_participant(options, dir)
                                             : detail::make_cyclone_participant(options, dir);
}
Participant::~Participant() = default;
Participant::Participant(Participant&&) noexcept = default;
Participant& Participant::operator=(Participant&&) noexcept = default;

Vendor Participant::vendor() const noexcept {
  return impl_->vendor();
}
std::uint32_t Participant::domain() const noexcept {
  return impl_->domain();
}

std::unique_ptr<detail::WriterBackend> Participant::create_writer_backend(
    const msg::TypeOps& ops, std::string_view topic, std::string_view profile,
    const WriterOptions& options) {
  return impl_->create_writer(ops, topic, profile, options);
}

std::unique_ptr<detail::ReaderBackend> Participant::create_reader_backend(
    const msg::TypeOps& ops, std::string_view topic, std::string_view profile) {
  return impl_->create_reader(ops, topic, profile);
}

// ---- WaitSet ----

WaitSet::WaitSet(Participant& participant) : impl_(participant.backend().create_waitset()) {}
WaitSet::~WaitSet() = default;
void WaitSet::attach_backend(detail::ReaderBackend& reader) {
  impl_->attach(reader);
}
WaitResult WaitSet::wait(std::chrono::nanoseconds timeout) noexcept {
  return impl_->wait(timeout);
}
void WaitSet::stop() noexcept {
  impl_->stop();
}
bool WaitSet::stopped() const noexcept {
  return impl_->stopped();
}

// ---- StopOnSignal ----

struct StopOnSignal::Impl {
  sigset_t set{};
  std::atomic<bool> requested{false};
  std::mutex mutex;
  std::vector<WaitSet*> waitsets;
  std::thread thread;
};

StopOnSignal::StopOnSignal() : impl_(std::make_unique<Impl>()) {
  sigemptyset(&impl_->set);
  sigaddset(&impl_->set, SIGINT);
  sigaddset(&impl_->set, SIGTERM);
  sigaddset(&impl_->set, SIGUSR2);  // private wake-up for the destructor
  if (pthread_sigmask(SIG_BLOCK, &impl_->set, nullptr) != 0) {
    throw std::runtime_error("StopOnSignal: pthread_sigmask failed");
  }
  impl_->thread = std::thread([impl = impl_.get()] {
    // Named so that it can be told apart: it exists before a service applies its real-time
    // profile, keeps the default scheduler and is off the sample path (it only waits for signals).
    pthread_setname_np(pthread_self(), "stop-signal");
    int sig = 0;
    while (sigwait(&impl->set, &sig) == 0) {
      if (sig == SIGUSR2) return;
      impl->requested = true;
      std::lock_guard lock(impl->mutex);
      for (auto* w : impl->waitsets) w->stop();
    }
  });
}

StopOnSignal::~StopOnSignal() {
  pthread_kill(impl_->thread.native_handle(), SIGUSR2);
  impl_->thread.join();
}

void StopOnSignal::attach(WaitSet& waitset) {
  std::lock_guard lock(impl_->mutex);
  impl_->waitsets.push_back(&waitset);
  if (impl_->requested) waitset.stop();
}

void StopOnSignal::detach(WaitSet& waitset) {
  std::lock_guard lock(impl_->mutex);
  std::erase(impl_->waitsets, &waitset);
}

bool StopOnSignal::requested() const noexcept {
  return impl_->requested;
}

}  // namespace pendant::dds
