// What pendantctl knows about the running stack: the newest sample of every status topic, kept per
// service. Filled by poll(), which takes whatever arrived since the last call.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "pendant/dds/dds.hpp"
#include "pendant/msg/all.hpp"

namespace pendant::ctl {

struct ServiceEntry {
  msg::ServiceHealth health{};
  std::uint64_t received_ns = 0;  ///< when pendantctl received the newest report
};

/// Latency of one stage of the chain, over the samples seen so far (microseconds): the age of the
/// sensor sample when the stage published what it computed from it (header.timestamp -
/// header.source_timestamp_sample; one host, one CLOCK_MONOTONIC). The difference between two
/// stages is the hop between them.
struct HopLatency {
  double last_us = 0.0;
  double max_us = 0.0;
  double sum_us = 0.0;
  std::uint64_t count = 0;
  double mean_us() const { return count > 0 ? sum_us / static_cast<double>(count) : 0.0; }
};

class StackView {
 public:
  explicit StackView(dds::Participant& participant);

  /// Takes every pending sample. Returns true if anything arrived.
  bool poll();

  const std::map<std::string, ServiceEntry>& services() const { return services_; }
  const std::optional<msg::ActiveController>& active_controller() const { return active_; }
  const std::optional<msg::EscTelemetry>& esc_telemetry() const { return esc_; }
  /// When the newest ESC telemetry arrived, ns CLOCK_MONOTONIC.
  std::uint64_t esc_received_ns() const { return esc_received_ns_; }
  const std::optional<msg::MotorThrusts>& thrusts() const { return thrusts_; }
  /// Keyed "1 ingest", "2 estimator", "3 controller", "4 esc_output" (chain order).
  const std::map<std::string, HopLatency>& hop_latency() const { return hops_; }

  /// True when `name`'s newest health report says it is active and arrived within `max_age_ns`.
  bool is_active(const std::string& name, std::uint64_t now_ns, std::uint64_t max_age_ns) const;

 private:
  dds::Reader<msg::ServiceHealth> health_reader_;
  dds::Reader<msg::ActiveController> active_reader_;
  dds::Reader<msg::EscTelemetry> esc_reader_;
  dds::Reader<msg::MotorThrusts> thrust_reader_;
  dds::Reader<msg::Measurement> measurement_reader_;
  dds::Reader<msg::JointStateEstimate> estimate_reader_;
  dds::Reader<msg::WrenchCommand> wrench_reader_;
  std::map<std::string, ServiceEntry> services_;
  std::optional<msg::ActiveController> active_;
  std::optional<msg::EscTelemetry> esc_;
  std::uint64_t esc_received_ns_ = 0;
  std::optional<msg::MotorThrusts> thrusts_;
  std::map<std::string, HopLatency> hops_;
  void add_age(const char* stage, const msg::SampleHeader& h);
};

/// "active", "inactive", ... for a health report (with "+degraded" when flagged).
std::string state_text(const msg::ServiceHealth& h);

}  // namespace pendant::ctl
