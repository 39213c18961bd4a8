// Fast DDS half of pendant::dds::RawReaders: a TopicDataType with the generated type's name, size
// and key that "deserializes" by copying the SerializedPayload (encapsulation header included), so
// the bytes come out as they arrived. Keys (WrenchCommand's channel) are computed by the generated
// type, so instances and exclusive ownership behave as for a typed reader.
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "fastdds_wait.hpp"
#include "raw_backend.hpp"

namespace pendant::dds::detail {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using eprosima::fastrtps::types::ReturnCode_t;

struct RawBuffer {
  std::vector<std::uint8_t> bytes;  // capacity: the type's maximum serialized size
  std::uint32_t size = 0;           // bytes received; > bytes.size(): did not fit (dropped)
};

class RawType final : public fdds::TopicDataType {
 public:
  explicit RawType(const msg::TypeOps& ops)
      : real_(static_cast<fdds::TopicDataType*>(ops.new_fastdds_type())) {
    setName(real_->getName());
    m_typeSize = real_->m_typeSize;
    m_isGetKeyDefined = real_->m_isGetKeyDefined;
  }
  bool serialize(void* /*data*/, SerializedPayload_t* /*payload*/) override { return false; }
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    auto* b = static_cast<RawBuffer*>(data);
    b->size = payload->length;
    if (payload->length <= b->bytes.size())
      std::memcpy(b->bytes.data(), payload->data, payload->length);
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<RawBuffer*>(data)->size; };
  }
  void* createData() override { return new RawBuffer{std::vector<std::uint8_t>(m_typeSize), 0}; }
  void deleteData(void* data) override { delete static_cast<RawBuffer*>(data); }
  bool getKey(void* data, InstanceHandle_t* handle, bool force_md5) override {
    if (!m_isGetKeyDefined) return false;
    auto* b = static_cast<RawBuffer*>(data);
    if (b->size > b->bytes.size()) return false;
    SerializedPayload_t p(b->size);
    std::memcpy(p.data, b->bytes.data(), b->size);
    p.length = b->size;
    void* sample = real_->createData();
    const bool ok = real_->deserialize(&p, sample) && real_->getKey(sample, handle, force_md5);
    real_->deleteData(sample);
    return ok;
  }

 private:
  std::unique_ptr<fdds::TopicDataType> real_;
};

class FastRaw final : public RawReadersBackend {
 public:
  FastRaw(std::shared_ptr<ParticipantBackend> owner, const std::filesystem::path& qos_dir)
      : owner_(std::move(owner)),
        participant_(const_cast<fdds::DomainParticipant*>(
            static_cast<const fdds::DomainParticipant*>(owner_->native_participant()))),
        profiles_(QosProfiles::load(qos_dir / kFastDdsProfiles, /*strict=*/false)) {
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (!subscriber_) throw std::runtime_error("Fast DDS: creating a subscriber failed");
    waitset_.attach_condition(guard_);
    active_.reserve(64);
  }
  ~FastRaw() override {
    for (auto& r : readers_) {
      waitset_.detach_condition(r.reader->get_statuscondition());
      r.type->deleteData(r.buffer);
      subscriber_->delete_datareader(r.reader);
    }
    waitset_.detach_condition(guard_);
    participant_->delete_subscriber(subscriber_);
  }

  std::size_t add(const msg::TypeOps& ops, std::string_view topic, std::string_view profile,
                  std::int32_t min_depth) override {
    const QosProfile& p = profiles_.reader(profile);  // throws naming the known profiles
    fdds::DataReaderQos qos;
    if (subscriber_->get_datareader_qos_from_profile(std::string(profile), qos) !=
        ReturnCode_t::RETCODE_OK) {
      throw std::invalid_argument("Fast DDS: no data_reader profile '" + std::string(profile) +
                                  "' in " + profiles_.file.string());
    }
    qos.data_sharing().off();  // the bytes must come through the RTPS payload
    if (qos.history().kind == fdds::KEEP_LAST_HISTORY_QOS && qos.history().depth < min_depth) {
      qos.history().depth = min_depth;
      auto& limits = qos.resource_limits();
      if (limits.max_samples_per_instance > 0 && limits.max_samples_per_instance < min_depth)
        limits.max_samples_per_instance = min_depth;
      if (limits.max_samples > 0 && limits.max_samples < min_depth) limits.max_samples = min_depth;
    }
    const std::string type_name(ops.type_name);
    fdds::TypeSupport ts = participant_->find_type(type_name);
    if (ts.empty()) {
      ts = fdds::TypeSupport(new RawType(ops));
      if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("Fast DDS: registering raw type " + type_name + " failed");
    } else if (dynamic_cast<RawType*>(ts.get()) == nullptr) {
      throw std::invalid_argument("Fast DDS: type " + type_name +
                                  " is already registered with typed support on this participant; "
                                  "use a participant of its own for raw readers");
    }
    const std::string name(topic);
    fdds::Topic* t = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw std::runtime_error("Fast DDS: creating topic " + name + " failed");
    fdds::DataReader* r = subscriber_->create_datareader(t, qos);
    if (!r) {
      throw std::runtime_error("Fast DDS: creating a raw reader on " + name + " with profile " +
                               p.name + " failed (see the Fast DDS error above)");
    }
    fdds::StatusCondition& c = r->get_statuscondition();
    c.set_enabled_statuses(fdds::StatusMask::data_available());
    if (waitset_.attach_condition(c) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("Fast DDS: attaching a raw reader to a wait set failed");
    readers_.push_back({r, ts, ts->createData()});
    return readers_.size() - 1;
  }
  std::size_t size() const noexcept override { return readers_.size(); }

  WaitResult wait(std::chrono::nanoseconds timeout) noexcept override {
    return detail::wait_on(waitset_, active_, timeout, stopped_);
  }

  std::size_t take(std::size_t reader, std::span<std::uint8_t> out) noexcept override {
    auto& r = readers_[reader];
    auto* b = static_cast<RawBuffer*>(r.buffer);
    fdds::SampleInfo info;
    while (r.reader->take_next_sample(b, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (b->size <= out.size() && b->size <= b->bytes.size())
        std::memcpy(out.data(), b->bytes.data(), b->size);
      return b->size;
    }
    return 0;
  }

  ReaderStatus status(std::size_t reader) noexcept override {
    ReaderStatus s;
    fdds::DataReader* r = readers_[reader].reader;
    fdds::SubscriptionMatchedStatus m;
    if (r->get_subscription_matched_status(m) == ReturnCode_t::RETCODE_OK)
      s.matched_writers = m.current_count;
    fdds::SampleLostStatus lost;
    if (r->get_sample_lost_status(lost) == ReturnCode_t::RETCODE_OK)
      s.samples_lost = static_cast<std::uint32_t>(lost.total_count);
    return s;
  }

  void stop() noexcept override {
    stopped_ = true;
    guard_.set_trigger_value(true);
  }

 private:
  struct Entry {
    fdds::DataReader* reader;
    fdds::TypeSupport type;
    void* buffer;
  };
  std::shared_ptr<ParticipantBackend> owner_;
  fdds::DomainParticipant* participant_;
  QosProfiles profiles_;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::WaitSet waitset_;
  fdds::GuardCondition guard_;
  fdds::ConditionSeq active_;
  std::vector<Entry> readers_;
  std::atomic<bool> stopped_{false};
};

}  // namespace

std::unique_ptr<RawReadersBackend> make_fastdds_raw(std::shared_ptr<ParticipantBackend> owner,
                                                    const std::filesystem::path& qos_dir) {
  return std::make_unique<FastRaw>(std::move(owner), qos_dir);
}

}  // namespace pendant::dds::detail
