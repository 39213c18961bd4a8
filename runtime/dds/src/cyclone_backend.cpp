// Cyclone DDS 0.10 (C API) backend of pendant::dds.
#include <dds/dds.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "backend.hpp"
#include "cyclone_qos.hpp"

namespace pendant::dds::detail {
namespace {

[[noreturn]] void fail(const std::string& what, dds_return_t rc, const std::string& hint) {
  throw std::runtime_error("Cyclone DDS: " + what + ": " + dds_strretcode(rc) + "; " + hint);
}

/// Creates the domain once per process with deploy/dds/cyclonedds.xml unless CYCLONEDDS_URI is set.
void ensure_domain(std::uint32_t domain, const std::filesystem::path& qos_dir) {
  static std::mutex mutex;
  static std::set<std::uint32_t> created;
  std::lock_guard lock(mutex);
  if (created.count(domain) != 0) return;
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri && *uri) {
    created.insert(domain);
    return;
  }
  const auto file = qos_dir / kCycloneConfig;
  std::ifstream in(file);
  if (!in) {
    throw std::runtime_error("Cyclone DDS: cannot read " + file.string() +
                             "; set PENDANT_QOS_DIR to deploy/dds or CYCLONEDDS_URI");
  }
  std::stringstream xml;
  xml << in.rdbuf();
  const dds_entity_t d = dds_create_domain(domain, xml.str().c_str());
  if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) {  // PRECONDITION: exists already, fine
    fail("creating domain " + std::to_string(domain) + " from " + file.string(), d,
         "check that file's XML");
  }
  created.insert(domain);
}

/// With DDS Security, Cyclone's background threads (gc, handshakes) use OpenSSL until its domain is
/// deleted, and OpenSSL frees its tables in an exit handler: a process that exits with the domain
/// still there crashed in OPENSSL_cleanup (SIGSEGV, seen with pendantctl). Exit handlers run in
/// reverse order of registration and OpenSSL registers its own when the security plugins load
/// (creating the first secure participant), so one registered after that shuts Cyclone down first.
void shut_down_before_openssl() {
  static std::once_flag once;
  std::call_once(once, [] { std::atexit([] { dds_delete(DDS_CYCLONEDDS_HANDLE); }); });
}

/// Sample memory for the C struct of one type (plain, fixed size: no pointers inside).
class CSample {
 public:
  explicit CSample(const msg::TypeOps& ops)
      : buf_((static_cast<const dds_topic_descriptor_t*>(ops.cyclone_descriptor)->m_size +
              sizeof(std::max_align_t) - 1) /
             sizeof(std::max_align_t)) {}
  void* get() noexcept { return buf_.data(); }

 private:
  std::vector<std::max_align_t> buf_;
};

class CycloneParticipant;

class CycloneWriter final : public WriterBackend {
 public:
  CycloneWriter(std::shared_ptr<ParticipantBackend> owner, dds_entity_t writer,
                const msg::TypeOps& ops)
      : owner_(std::move(owner)), writer_(writer), ops_(ops), sample_(ops) {}
  ~CycloneWriter() override { dds_delete(writer_); }

  bool write(const void* neutral) noexcept override {
    ops_.to_cyclone(neutral, sample_.get());
    return dds_write(writer_, sample_.get()) >= 0;
  }
  bool assert_liveliness() noexcept override { return dds_assert_liveliness(writer_) >= 0; }
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) noexcept override {
    return dds_wait_for_acks(writer_, timeout.count()) >= 0;
  }
  WriterStatus status() noexcept override {
    WriterStatus s;
    dds_publication_matched_status_t m{};
    if (dds_get_publication_matched_status(writer_, &m) >= 0) {
      s.matched_readers = static_cast<std::int32_t>(m.current_count);
    }
    dds_offered_deadline_missed_status_t d{};
    if (dds_get_offered_deadline_missed_status(writer_, &d) >= 0) {
      s.offered_deadline_missed = d.total_count;
    }
    dds_liveliness_lost_status_t l{};
    if (dds_get_liveliness_lost_status(writer_, &l) >= 0) s.liveliness_lost = l.total_count;
    return s;
  }

 private:
  std::shared_ptr<ParticipantBackend> owner_;
  dds_entity_t writer_;
  const msg::TypeOps& ops_;
  CSample sample_;
};

class CycloneReader final : public ReaderBackend {
 public:
  CycloneReader(std::shared_ptr<ParticipantBackend> owner, dds_entity_t reader,
                const msg::TypeOps& ops)
      : owner_(std::move(owner)), reader_(reader), ops_(ops), sample_(ops) {
    condition_ = dds_create_readcondition(reader_, DDS_ANY_STATE);
    if (condition_ < 0) {
      dds_delete(reader_);
      fail("creating a read condition", condition_, "report this as a bug");
    }
  }
  ~CycloneReader() override { dds_delete(reader_); }

  void set_on_data_available(void (*callback)(void*), void* context) override {
    callback_ = callback;
    context_ = context;
    dds_listener_t* listener = dds_create_listener(this);
    if (callback != nullptr) {
      dds_lset_data_available(listener, [](dds_entity_t, void* self) {
        const auto* r = static_cast<const CycloneReader*>(self);
        r->callback_(r->context_);
      });
    }
    const dds_return_t rc = dds_set_listener(reader_, listener);
    dds_delete_listener(listener);
    if (rc < 0) fail("setting a data-available listener", rc, "report this as a bug");
  }

  bool take(void* neutral) noexcept override {
    void* ptrs[1] = {sample_.get()};
    dds_sample_info_t info{};
    // Skip sample-less notifications (dispose/unregister) so a true return always has data.
    while (dds_take(reader_, ptrs, &info, 1, 1) == 1) {
      if (info.valid_data) {
        ops_.from_cyclone(sample_.get(), neutral);
        return true;
      }
    }
    return false;
  }
  ReaderStatus status() noexcept override {
    ReaderStatus s;
    dds_subscription_matched_status_t m{};
    if (dds_get_subscription_matched_status(reader_, &m) >= 0) {
      s.matched_writers = static_cast<std::int32_t>(m.current_count);
    }
    dds_requested_deadline_missed_status_t d{};
    if (dds_get_requested_deadline_missed_status(reader_, &d) >= 0) {
      s.requested_deadline_missed = d.total_count;
    }
    dds_liveliness_changed_status_t l{};
    if (dds_get_liveliness_changed_status(reader_, &l) >= 0) {
      s.alive_writers = static_cast<std::int32_t>(l.alive_count);
      s.not_alive_writers = static_cast<std::int32_t>(l.not_alive_count);
    }
    dds_sample_lost_status_t lost{};
    if (dds_get_sample_lost_status(reader_, &lost) >= 0) s.samples_lost = lost.total_count;
    return s;
  }
  dds_entity_t condition() const noexcept { return condition_; }

 private:
  std::shared_ptr<ParticipantBackend> owner_;
  dds_entity_t reader_;
  dds_entity_t condition_ = 0;
  const msg::TypeOps& ops_;
  CSample sample_;
  void (*callback_)(void*) = nullptr;
  void* context_ = nullptr;
};

class CycloneWaitSet final : public WaitSetBackend {
 public:
  CycloneWaitSet(std::shared_ptr<ParticipantBackend> owner, dds_entity_t participant)
      : owner_(std::move(owner)) {
    waitset_ = dds_create_waitset(participant);
    if (waitset_ < 0) fail("creating a wait set", waitset_, "report this as a bug");
    guard_ = dds_create_guardcondition(participant);
    if (guard_ < 0) fail("creating a guard condition", guard_, "report this as a bug");
    dds_waitset_attach(waitset_, guard_, guard_);
  }
  ~CycloneWaitSet() override {
    dds_delete(waitset_);
    dds_delete(guard_);
  }
  void attach(ReaderBackend& reader) override {
    auto* r = dynamic_cast<CycloneReader*>(&reader);
    if (!r) throw std::invalid_argument("WaitSet: reader belongs to another DDS vendor");
    const dds_return_t rc = dds_waitset_attach(waitset_, r->condition(), r->condition());
    if (rc < 0)
      fail("attaching a reader to a wait set", rc, "use a reader of the same participant");
  }
  WaitResult wait(std::chrono::nanoseconds timeout) noexcept override {
    if (stopped_) return WaitResult::kStopped;
    dds_attach_t triggered[16];
    const dds_return_t n = dds_waitset_wait(waitset_, triggered, 16, timeout.count());
    if (stopped_) return WaitResult::kStopped;
    return n > 0 ? WaitResult::kData : WaitResult::kTimeout;
  }
  void stop() noexcept override {
    stopped_ = true;
    dds_set_guardcondition(guard_, true);
  }
  bool stopped() const noexcept override { return stopped_; }

 private:
  std::shared_ptr<ParticipantBackend> owner_;
  dds_entity_t waitset_;
  dds_entity_t guard_;
  std::atomic<bool> stopped_{false};
};

class CycloneParticipant final : public ParticipantBackend {
 public:
  CycloneParticipant(const ParticipantOptions& o, const std::filesystem::path& qos_dir)
      : domain_(o.domain),
        profiles_(QosProfiles::load(qos_dir / kCycloneProfiles, /*strict=*/true)) {
    ensure_domain(o.domain, qos_dir);
    dds_qos_t* q = dds_create_qos();
    dds_qset_entity_name(q, o.name.c_str());
    for (const auto& [name, value] : security_properties(o.security, o.name, Vendor::kCycloneDds))
      dds_qset_prop(q, name.c_str(), value.c_str());
    participant_ = dds_create_participant(o.domain, q, nullptr);
    dds_delete_qos(q);
    if (participant_ >= 0 && o.security.enabled()) shut_down_before_openssl();
    if (participant_ < 0) {
      fail("creating a participant on domain " + std::to_string(o.domain), participant_,
           "check CYCLONEDDS_URI / deploy/dds/cyclonedds.xml and that a network interface "
           "(at least lo with multicast) is up" +
               std::string(o.security.enabled() ? kSecurityHint : ""));
    }
  }
  ~CycloneParticipant() override { dds_delete(participant_); }

  Vendor vendor() const noexcept override { return Vendor::kCycloneDds; }
  std::uint32_t domain() const noexcept override { return domain_; }

  std::unique_ptr<WriterBackend> create_writer(const msg::TypeOps& ops, std::string_view topic,
                                               std::string_view profile,
                                               const WriterOptions& options) override {
    const QosProfile& p = profiles_.writer(profile);
    CycloneQos qos(p);
    if (options.ownership_strength) {
      if (p.ownership != QosProfile::Ownership::kExclusive) {
        throw std::invalid_argument("ownership_strength given for profile '" + p.name +
                                    "', which has SHARED ownership; use an EXCLUSIVE profile");
      }
      dds_qset_ownership_strength(qos.q, *options.ownership_strength);
    }
    const dds_entity_t w = dds_create_writer(participant_, find_topic(ops, topic), qos.q, nullptr);
    if (w < 0) fail("creating a writer on " + std::string(topic), w, "check profile " + p.name);
    return std::make_unique<CycloneWriter>(shared_from_this(), w, ops);
  }

  std::unique_ptr<ReaderBackend> create_reader(const msg::TypeOps& ops, std::string_view topic,
                                               std::string_view profile) override {
    const QosProfile& p = profiles_.reader(profile);
    CycloneQos qos(p);
    const dds_entity_t r = dds_create_reader(participant_, find_topic(ops, topic), qos.q, nullptr);
    if (r < 0) fail("creating a reader on " + std::string(topic), r, "check profile " + p.name);
    return std::make_unique<CycloneReader>(shared_from_this(), r, ops);
  }

  std::unique_ptr<WaitSetBackend> create_waitset() override {
    return std::make_unique<CycloneWaitSet>(shared_from_this(), participant_);
  }
  const void* native_participant() const noexcept override { return &participant_; }

 private:
  dds_entity_t find_topic(const msg::TypeOps& ops, std::string_view name) {
    std::lock_guard lock(mutex_);
    const std::string key(name);
    if (auto it = topics_.find(key); it != topics_.end()) {
      if (it->second.second != &ops) {
        throw std::invalid_argument("topic '" + key + "' already used with type " +
                                    std::string(it->second.second->type_name));
      }
      return it->second.first;
    }
    const dds_entity_t t = dds_create_topic(
        participant_, static_cast<const dds_topic_descriptor_t*>(ops.cyclone_descriptor),
        key.c_str(), nullptr, nullptr);
    if (t < 0) fail("creating topic " + key, t, "topic names may hold letters, digits, _ and /");
    topics_.emplace(key, std::make_pair(t, &ops));
    return t;
  }

  std::uint32_t domain_;
  QosProfiles profiles_;
  dds_entity_t participant_ = 0;
  std::mutex mutex_;
  std::map<std::string, std::pair<dds_entity_t, const msg::TypeOps*>> topics_;
};

}  // namespace

std::shared_ptr<ParticipantBackend> make_cyclone_participant(const ParticipantOptions& options,
                                                             const std::filesystem::path& qos_dir) {
  return std::make_shared<CycloneParticipant>(options, qos_dir);
}

}  // namespace pendant::dds::detail
