// Fast DDS 2.9 (DDS C++ API) backend of pendant::dds.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>

#include "backend.hpp"
#include "fastdds_wait.hpp"

namespace pendant::dds::detail {
namespace {

namespace fdds = eprosima::fastdds::dds;

/// Throws unless a network interface holds IPv4 `address` and is up with carrier. Fast DDS drops a
/// whitelisted interface that is not running ("All whitelist interfaces were filtered out") and
/// then creates a participant that never talks; this says so while configuring instead.
void require_running_interface(const std::string& address) {
  in_addr wanted{};
  if (::inet_pton(AF_INET, address.c_str(), &wanted) != 1) {
    throw std::invalid_argument("Fast DDS: interface " + address + ": not an IPv4 address");
  }
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return;  // cannot tell: let Fast DDS decide
  std::string name;
  unsigned flags = 0;
  for (const ifaddrs* i = list; i != nullptr; i = i->ifa_next) {
    if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET) continue;
    const auto* in = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    if (in->sin_addr.s_addr == wanted.s_addr) {
      name = i->ifa_name;
      flags = i->ifa_flags;
      break;
    }
  }
  ::freeifaddrs(list);
  const std::string what = " (PENDANT_FASTDDS_INTERFACE / --fastdds-interface): ";
  if (name.empty()) {
    throw std::invalid_argument("Fast DDS: interface " + address + what +
                                "no network interface has this address");
  }
  if ((flags & IFF_UP) == 0 || (flags & IFF_RUNNING) == 0) {
    throw std::invalid_argument("Fast DDS: interface " + address + what + name + " is " +
                                ((flags & IFF_UP) == 0 ? "down" : "up without carrier") +
                                "; Fast DDS would filter it out and never talk (bring it up, or "
                                "start once the link has carrier)");
  }
}
using eprosima::fastrtps::types::ReturnCode_t;

/// Loads the profile file once per process (Fast DDS refuses to load a profile name twice).
void ensure_profiles_loaded(const std::filesystem::path& file) {
  static std::mutex mutex;
  static std::set<std::filesystem::path> loaded;
  std::lock_guard lock(mutex);
  if (loaded.count(file) != 0) return;
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(file.string()) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(
        "Fast DDS: cannot load QoS profiles from " + file.string() +
        " (see the Fast DDS XML error above); set PENDANT_QOS_DIR to deploy/dds");
  }
  loaded.insert(file);
}

class FastParticipant;

class FastWriter final : public WriterBackend {
 public:
  FastWriter(std::shared_ptr<ParticipantBackend> owner, fdds::Publisher* publisher,
             fdds::DataWriter* writer, const msg::TypeOps& ops, fdds::TypeSupport type)
      : owner_(std::move(owner)),
        publisher_(publisher),
        writer_(writer),
        ops_(ops),
        type_(std::move(type)),
        sample_(type_->createData()) {}
  ~FastWriter() override {
    publisher_->delete_datawriter(writer_);
    type_->deleteData(sample_);
  }

  bool write(const void* neutral) noexcept override {
    ops_.to_fastdds(neutral, sample_);
    return writer_->write(sample_);
  }
  bool assert_liveliness() noexcept override {
    return writer_->assert_liveliness() == ReturnCode_t::RETCODE_OK;
  }
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) noexcept override {
    return writer_->wait_for_acknowledgments(detail::to_fastdds_duration(timeout)) ==
           ReturnCode_t::RETCODE_OK;
  }
  WriterStatus status() noexcept override {
    WriterStatus s;
    fdds::PublicationMatchedStatus m;
    if (writer_->get_publication_matched_status(m) == ReturnCode_t::RETCODE_OK) {
      s.matched_readers = m.current_count;
    }
    fdds::OfferedDeadlineMissedStatus d;
    if (writer_->get_offered_deadline_missed_status(d) == ReturnCode_t::RETCODE_OK) {
      s.offered_deadline_missed = static_cast<std::uint32_t>(d.total_count);
    }
    fdds::LivelinessLostStatus l;
    if (writer_->get_liveliness_lost_status(l) == ReturnCode_t::RETCODE_OK) {
      s.liveliness_lost = static_cast<std::uint32_t>(l.total_count);
    }
    return s;
  }

 private:
  std::shared_ptr<ParticipantBackend> owner_;
  fdds::Publisher* publisher_;
  fdds::DataWriter* writer_;
  const msg::TypeOps& ops_;
  fdds::TypeSupport type_;
  void* sample_;
};

class FastReader final : public ReaderBackend {
 public:
  FastReader(std::shared_ptr<ParticipantBackend> owner, fdds::Subscriber* subscriber,
             fdds::DataReader* reader, const msg::TypeOps& ops, fdds::TypeSupport type)
      : owner_(std::move(owner)),
        subscriber_(subscriber),
        reader_(reader),
        ops_(ops),
        type_(std::move(type)),
        sample_(type_->createData()) {}
  ~FastReader() override {
    reader_->set_listener(nullptr, fdds::StatusMask::none());
    subscriber_->delete_datareader(reader_);
    type_->deleteData(sample_);
  }

  void set_on_data_available(void (*callback)(void*), void* context) override {
    listener_.callback = callback;
    listener_.context = context;
    const bool on = callback != nullptr;
    if (reader_->set_listener(on ? &listener_ : nullptr,
                              on ? fdds::StatusMask::data_available() : fdds::StatusMask::none()) !=
        ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS: setting a data-available listener failed");
    }
  }

  bool take(void* neutral) noexcept override {
    fdds::SampleInfo info;
    // Skip sample-less notifications (dispose/unregister) so a true return always has data.
    while (reader_->take_next_sample(sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        ops_.from_fastdds(sample_, neutral);
        return true;
      }
    }
    return false;
  }
  ReaderStatus status() noexcept override {
    ReaderStatus s;
    fdds::SubscriptionMatchedStatus m;
    if (reader_->get_subscription_matched_status(m) == ReturnCode_t::RETCODE_OK) {
      s.matched_writers = m.current_count;
    }
    fdds::RequestedDeadlineMissedStatus d;
    if (reader_->get_requested_deadline_missed_status(d) == ReturnCode_t::RETCODE_OK) {
      s.requested_deadline_missed = static_cast<std::uint32_t>(d.total_count);
    }
    fdds::LivelinessChangedStatus l;
    if (reader_->get_liveliness_changed_status(l) == ReturnCode_t::RETCODE_OK) {
      s.alive_writers = l.alive_count;
      s.not_alive_writers = l.not_alive_count;
    }
    fdds::SampleLostStatus lost;
    if (reader_->get_sample_lost_status(lost) == ReturnCode_t::RETCODE_OK) {
      s.samples_lost = static_cast<std::uint32_t>(lost.total_count);
    }
    return s;
  }
  fdds::DataReader* reader() const noexcept { return reader_; }

 private:
  struct Listener final : fdds::DataReaderListener {
    void (*callback)(void*) = nullptr;
    void* context = nullptr;
    void on_data_available(fdds::DataReader* /*reader*/) override { callback(context); }
  };
  Listener listener_;
  std::shared_ptr<ParticipantBackend> owner_;
  fdds::Subscriber* subscriber_;
  fdds::DataReader* reader_;
  const msg::TypeOps& ops_;
  fdds::TypeSupport type_;
  void* sample_;
};

class FastWaitSet final : public WaitSetBackend {
 public:
  explicit FastWaitSet(std::shared_ptr<ParticipantBackend> owner) : owner_(std::move(owner)) {
    waitset_.attach_condition(guard_);
    active_.reserve(64);  // wait() fills it without allocating
  }
  ~FastWaitSet() override {
    for (auto* c : conditions_) waitset_.detach_condition(*c);
    waitset_.detach_condition(guard_);
  }
  void attach(ReaderBackend& reader) override {
    auto* r = dynamic_cast<FastReader*>(&reader);
    if (!r) throw std::invalid_argument("WaitSet: reader belongs to another DDS vendor");
    fdds::StatusCondition& c = r->reader()->get_statuscondition();
    c.set_enabled_statuses(fdds::StatusMask::data_available());
    if (waitset_.attach_condition(c) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS: attaching a reader to a wait set failed");
    }
    conditions_.push_back(&c);
  }
  WaitResult wait(std::chrono::nanoseconds timeout) noexcept override {
    return detail::wait_on(waitset_, active_, timeout, stopped_);
  }
  void stop() noexcept override {
    stopped_ = true;
    guard_.set_trigger_value(true);
  }
  bool stopped() const noexcept override { return stopped_; }

 private:
  std::shared_ptr<ParticipantBackend> owner_;
  fdds::WaitSet waitset_;
  fdds::GuardCondition guard_;
  fdds::ConditionSeq active_;
  std::vector<fdds::StatusCondition*> conditions_;
  std::atomic<bool> stopped_{false};
};

class FastParticipant final : public ParticipantBackend {
 public:
  FastParticipant(const ParticipantOptions& o, const std::filesystem::path& qos_dir)
      : domain_(o.domain),
        udp_only_(o.fastdds_udp_only),
        // Parsed leniently only to name the known profiles in errors; Fast DDS reads the QoS
        // itself.
        profiles_(QosProfiles::load(qos_dir / kFastDdsProfiles, /*strict=*/false)) {
    ensure_profiles_loaded(qos_dir / kFastDdsProfiles);
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos pqos = factory->get_default_participant_qos();
    pqos.name(o.name);
    if (!o.fastdds_interface.empty() && !udp_only_) {
      // The one check of the combination, whichever way it was set (environment, options, code).
      throw std::invalid_argument("Fast DDS: interface " + o.fastdds_interface +
                                  " (PENDANT_FASTDDS_INTERFACE / --fastdds-interface) needs "
                                  "PENDANT_FASTDDS_TRANSPORT=udp (shared memory has no interface), "
                                  "not shm");
    }
    if (udp_only_) {
      pqos.transport().use_builtin_transports = false;
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      // Whitelisted: discovery (multicast SPDP) and data use this interface only, and the
      // participant announces only its address.
      if (!o.fastdds_interface.empty()) {
        require_running_interface(o.fastdds_interface);
        udp->interfaceWhiteList.push_back(o.fastdds_interface);
      }
      pqos.transport().user_transports.push_back(udp);
    }
    for (const auto& [name, value] : security_properties(o.security, o.name, Vendor::kFastDds))
      pqos.properties().properties().emplace_back(name, value);
    participant_ = factory->create_participant(o.domain, pqos);
    if (!participant_) {
      throw std::runtime_error("Fast DDS: creating a participant on domain " +
                               std::to_string(o.domain) +
                               " failed (see the Fast DDS error above); check the network, or try "
                               "PENDANT_FASTDDS_TRANSPORT=udp if shared memory (shm) was asked for "
                               "where it is unavailable" +
                               std::string(o.security.enabled() ? kSecurityHint : ""));
    }
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (!publisher_ || !subscriber_) {
      throw std::runtime_error("Fast DDS: creating the publisher/subscriber failed");
    }
  }
  ~FastParticipant() override {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  Vendor vendor() const noexcept override { return Vendor::kFastDds; }
  std::uint32_t domain() const noexcept override { return domain_; }

  std::unique_ptr<WriterBackend> create_writer(const msg::TypeOps& ops, std::string_view topic,
                                               std::string_view profile,
                                               const WriterOptions& options) override {
    const QosProfile& p = profiles_.writer(profile);  // throws naming the known profiles
    fdds::DataWriterQos qos;
    if (publisher_->get_datawriter_qos_from_profile(std::string(profile), qos) !=
        ReturnCode_t::RETCODE_OK) {
      throw std::invalid_argument("Fast DDS: no data_writer profile '" + std::string(profile) +
                                  "' in " + profiles_.file.string());
    }
    if (options.ownership_strength) {
      if (p.ownership != QosProfile::Ownership::kExclusive) {
        throw std::invalid_argument("ownership_strength given for profile '" + p.name +
                                    "', which has SHARED ownership; use an EXCLUSIVE profile");
      }
      qos.ownership_strength().value = static_cast<std::uint32_t>(*options.ownership_strength);
    }
    if (udp_only_) qos.data_sharing().off();
    auto [t, type] = find_topic(ops, topic);
    fdds::DataWriter* w = publisher_->create_datawriter(t, qos);
    if (!w) {
      throw std::runtime_error("Fast DDS: creating a writer on " + std::string(topic) +
                               " with profile " + p.name +
                               " failed (see the Fast DDS error above)");
    }
    return std::make_unique<FastWriter>(shared_from_this(), publisher_, w, ops, type);
  }

  std::unique_ptr<ReaderBackend> create_reader(const msg::TypeOps& ops, std::string_view topic,
                                               std::string_view profile) override {
    const QosProfile& p = profiles_.reader(profile);
    fdds::DataReaderQos qos;
    if (subscriber_->get_datareader_qos_from_profile(std::string(profile), qos) !=
        ReturnCode_t::RETCODE_OK) {
      throw std::invalid_argument("Fast DDS: no data_reader profile '" + std::string(profile) +
                                  "' in " + profiles_.file.string());
    }
    if (udp_only_) qos.data_sharing().off();
    auto [t, type] = find_topic(ops, topic);
    fdds::DataReader* r = subscriber_->create_datareader(t, qos);
    if (!r) {
      throw std::runtime_error("Fast DDS: creating a reader on " + std::string(topic) +
                               " with profile " + p.name +
                               " failed (see the Fast DDS error above)");
    }
    return std::make_unique<FastReader>(shared_from_this(), subscriber_, r, ops, type);
  }

  std::unique_ptr<WaitSetBackend> create_waitset() override {
    return std::make_unique<FastWaitSet>(shared_from_this());
  }
  const void* native_participant() const noexcept override { return participant_; }

 private:
  std::pair<fdds::Topic*, fdds::TypeSupport> find_topic(const msg::TypeOps& ops,
                                                        std::string_view name) {
    std::lock_guard lock(mutex_);
    const std::string type_name(ops.type_name);
    auto type_it = types_.find(type_name);
    if (type_it == types_.end()) {
      fdds::TypeSupport ts(static_cast<fdds::TopicDataType*>(ops.new_fastdds_type()));
      if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
        throw std::runtime_error("Fast DDS: registering type " + type_name + " failed");
      }
      type_it = types_.emplace(type_name, ts).first;
    }
    const std::string key(name);
    if (auto it = topics_.find(key); it != topics_.end()) {
      if (it->second->get_type_name() != type_name) {
        throw std::invalid_argument("topic '" + key + "' already used with type " +
                                    it->second->get_type_name());
      }
      return {it->second, type_it->second};
    }
    fdds::Topic* t = participant_->create_topic(key, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw std::runtime_error("Fast DDS: creating topic " + key + " failed");
    topics_.emplace(key, t);
    return {t, type_it->second};
  }

  std::uint32_t domain_;
  bool udp_only_;
  QosProfiles profiles_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, fdds::TypeSupport> types_;
  std::map<std::string, fdds::Topic*> topics_;
};

}  // namespace

std::shared_ptr<ParticipantBackend> make_fastdds_participant(const ParticipantOptions& options,
                                                             const std::filesystem::path& qos_dir) {
  return std::make_shared<FastParticipant>(options, qos_dir);
}

}  // namespace pendant::dds::detail
