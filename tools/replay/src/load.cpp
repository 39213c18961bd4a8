#include "pendant/replay/load.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstring>
#include <memory>

#include "pendant/mcap/reader.hpp"

namespace pendant::replay {
namespace {

namespace fdds = eprosima::fastdds::dds;

/// One decoder per type: the Fast DDS generated type deserializes XCDR1 of either endianness.
template <msg::TopicType T>
class Decoder {
 public:
  Decoder()
      : ops_(msg::Traits<T>::ops()),
        type_(static_cast<fdds::TopicDataType*>(ops_.new_fastdds_type())),
        sample_(type_->createData()) {}
  ~Decoder() { type_->deleteData(sample_); }
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;
  bool decode(std::span<const std::uint8_t> cdr, T& out) {
    eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<std::uint32_t>(cdr.size()));
    std::memcpy(p.data, cdr.data(), cdr.size());
    p.length = static_cast<std::uint32_t>(cdr.size());
    if (!type_->deserialize(&p, sample_)) return false;
    ops_.from_fastdds(sample_, &out);
    return true;
  }

 private:
  const msg::TypeOps& ops_;
  std::unique_ptr<fdds::TopicDataType> type_;
  void* sample_;
};

template <msg::TopicType T>
bool take(std::vector<Stamped<T>>& into, const mcap::MessageView& m, LoadReport& report) {
  static thread_local Decoder<T> decoder;
  Stamped<T> s{m.log_time, {}};
  if (!decoder.decode(m.data, s.msg)) {
    ++report.undecodable;
    return false;
  }
  into.push_back(s);
  return true;
}

}  // namespace

RecordedRun load(std::span<const std::uint8_t> file, LoadReport& report) {
  RecordedRun run;
  const auto r = mcap::read(file, [&](const mcap::ChannelInfo& c, const mcap::MessageView& m) {
    ++report.messages;
    // Channels by topic (one per topic in a pendant-record file); the type check is the schema's.
    const std::string_view t = c.topic;
    if (t == msg::Traits<msg::Attitude>::kTopicName) {
      take(run.attitude, m, report);
    } else if (t == msg::Traits<msg::Velocity>::kTopicName) {
      take(run.velocity, m, report);
    } else if (t == msg::Traits<msg::Measurement>::kTopicName) {
      take(run.measurement, m, report);
    } else if (t == msg::Traits<msg::MotorThrusts>::kTopicName) {
      take(run.thrusts, m, report);
    } else if (t == msg::Traits<msg::JointStateEstimate>::kTopicName) {
      take(run.estimate, m, report);
    } else if (t == msg::Traits<msg::WrenchCommand>::kTopicName) {
      if (take(run.wrench, m, report) && run.wrench.back().msg.channel != 0) run.wrench.pop_back();
    } else if (t == msg::Traits<msg::ControllerSwitchRequest>::kTopicName) {
      take(run.switch_requests, m, report);
    } else if (t == msg::Traits<msg::ActiveController>::kTopicName) {
      take(run.active, m, report);
    }
  });
  report.complete = r.complete;
  report.error = r.error;
  return run;
}

}  // namespace pendant::replay
