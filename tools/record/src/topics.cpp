#include "topics.hpp"

#include <stdexcept>
#include <string>

#include "pendant/msg/all.hpp"
#include "record_schemas.hpp"

namespace pendant::record {
namespace {

struct Row {
  std::string_view topic;
  const msg::TypeOps& (*ops)();
  std::string_view profile;
};

template <msg::TopicType T>
constexpr Row row(std::string_view profile) {
  return {msg::Traits<T>::kTopicName, &msg::Traits<T>::ops, profile};
}

// To record another topic (e.g. PX4's from idl/px4): one row, its type and its readers' profile.
// The profile must match the writers' QoS as the topic's own readers do (a reliable reader does
// not match a best-effort writer; an exclusive-ownership one only an exclusive writer).
const Row kTable[] = {
    row<msg::Attitude>("sensor"),           row<msg::Velocity>("sensor"),
    row<msg::Acceleration>("sensor"),       row<msg::Measurement>("stream"),
    row<msg::JointStateEstimate>("stream"), row<msg::WrenchCommand>("command"),
    row<msg::MotorThrusts>("stream"),       row<msg::ActiveController>("state"),
    row<msg::ArmCommand>("state"),          row<msg::ControllerSwitchRequest>("event"),
    row<msg::DisturbanceCommand>("event"),  row<msg::EscTelemetry>("diagnostics"),
    row<msg::ServiceHealth>("diagnostics"), row<msg::LatencyTrace>("stream"),
    row<msg::OperatorHeartbeat>("event"),
};

}  // namespace

std::vector<RecordedTopic> recorded_topics() {
  std::vector<RecordedTopic> out;
  for (const Row& r : kTable) {
    const msg::TypeOps& ops = r.ops();
    const generated::Schema* schema = nullptr;
    for (const auto& s : generated::kSchemas)
      if (s.type_name == ops.type_name) schema = &s;
    if (schema == nullptr)
      throw std::logic_error("pendant-record: no generated schema for " +
                             std::string(ops.type_name));
    out.push_back({r.topic, &ops, r.profile, schema->type_name, schema->idl,
                   schema->header_timestamp_offset});
  }
  return out;
}

}  // namespace pendant::record
