// The topics pendant-record records: one row per topic (type, DDS topic, reader QoS profile). The
// MCAP schema of each row (omgidl text, root type name, where header.timestamp is) is generated at
// build time from idl/ (gen/record_schemas.py), looked up by the type's wire name.
#pragma once

#include <string_view>
#include <vector>

#include "pendant/msg/type_ops.hpp"

namespace pendant::record {

struct RecordedTopic {
  std::string_view topic;        ///< DDS topic = MCAP channel topic
  const msg::TypeOps* ops;       ///< type support (raw readers need its descriptor / key)
  std::string_view profile;      ///< reader QoS profile: the one the topic's consumers use
  std::string_view schema_name;  ///< "pendant::wire::X"
  std::string_view schema_idl;   ///< omgidl text, includes resolved
  int header_timestamp_offset;   ///< XCDR1 body offset of header.timestamp, -1: none
};

/// Every recorded topic, in table order (the MCAP channel ids follow it). @throws std::logic_error
/// if a row's type has no generated schema (a build error in practice).
std::vector<RecordedTopic> recorded_topics();

}  // namespace pendant::record
