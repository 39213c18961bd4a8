// A QosProfile (qos_profile.hpp, from deploy/dds/*.xml) as Cyclone DDS QoS: the one mapping the
// typed backend (cyclone_backend.cpp) and the raw readers (raw_cyclone.cpp) share, so a raw reader
// of a profile matches exactly the writers a typed reader of that profile matches.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <optional>

#include "pendant/dds/qos_profile.hpp"

namespace pendant::dds::detail {

inline dds_duration_t to_cyclone_duration(const std::optional<std::chrono::nanoseconds>& d) {
  return d ? static_cast<dds_duration_t>(d->count()) : DDS_INFINITY;
}

/// Owns a dds_qos_t built from a profile.
struct CycloneQos {
  explicit CycloneQos(const QosProfile& p) : q(dds_create_qos()) {
    using P = QosProfile;
    dds_qset_reliability(q,
                         p.reliability == P::Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                                    : DDS_RELIABILITY_BEST_EFFORT,
                         static_cast<dds_duration_t>(p.max_blocking_time.count()));
    dds_qset_durability(q, p.durability == P::Durability::kTransientLocal
                               ? DDS_DURABILITY_TRANSIENT_LOCAL
                               : DDS_DURABILITY_VOLATILE);
    dds_qset_history(
        q, p.history == P::History::kKeepAll ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
        p.depth);
    dds_qset_deadline(q, to_cyclone_duration(p.deadline));
    const auto kind = p.liveliness == P::Liveliness::kManualByTopic ? DDS_LIVELINESS_MANUAL_BY_TOPIC
                      : p.liveliness == P::Liveliness::kManualByParticipant
                          ? DDS_LIVELINESS_MANUAL_BY_PARTICIPANT
                          : DDS_LIVELINESS_AUTOMATIC;
    dds_qset_liveliness(q, kind, to_cyclone_duration(p.lease_duration));
    dds_qset_ownership(q, p.ownership == P::Ownership::kExclusive ? DDS_OWNERSHIP_EXCLUSIVE
                                                                  : DDS_OWNERSHIP_SHARED);
    // Final types: XCDR1 on the wire, which Fast DDS 2.9 understands (docs/dds-interop.md).
    const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
    dds_qset_data_representation(q, 1, &xcdr1);
  }
  ~CycloneQos() { dds_delete_qos(q); }
  CycloneQos(const CycloneQos&) = delete;
  CycloneQos& operator=(const CycloneQos&) = delete;
  dds_qos_t* q;
};

}  // namespace pendant::dds::detail
