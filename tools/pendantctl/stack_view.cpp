#include "stack_view.hpp"

#include "pendant/rt/clock.hpp"
#include "pendant/service/health_reporter.hpp"

namespace pendant::ctl {

using service::text_of;

StackView::StackView(dds::Participant& participant)
    : health_reader_(participant.create_reader<msg::ServiceHealth>("diagnostics")),
      active_reader_(participant.create_reader<msg::ActiveController>("state")),
      esc_reader_(participant.create_reader<msg::EscTelemetry>("diagnostics")),
      thrust_reader_(participant.create_reader<msg::MotorThrusts>("stream")),
      latency_reader_(participant.create_reader<msg::LatencyTrace>("diagnostics")) {}

bool StackView::poll() {
  bool any = false;
  const std::uint64_t now = rt::monotonic_ns();
  msg::ServiceHealth h;
  while (health_reader_.take(h)) {
    auto& e = services_[std::string(text_of(h.service_name))];
    e.health = h;
    e.received_ns = now;
    any = true;
  }
  msg::ActiveController a;
  while (active_reader_.take(a)) {
    active_ = a;
    any = true;
  }
  msg::EscTelemetry t;
  while (esc_reader_.take(t)) {
    esc_ = t;
    any = true;
  }
  msg::MotorThrusts m;
  while (thrust_reader_.take(m)) {
    thrusts_ = m;
    any = true;
  }
  msg::LatencyTrace trace;
  while (latency_reader_.take(trace)) {
    // hop i: from the previous stage's publication (the sensor sample for the first) to this one's.
    std::uint64_t prev = trace.header.source_timestamp_sample;
    for (std::uint32_t i = 0; i < trace.hop_count && i < trace.hops.size(); ++i) {
      const auto& hop = trace.hops[i];
      if (hop.published >= prev && prev != 0) {
        auto& s = hops_[std::to_string(hop.stage)];
        s.last_us = static_cast<double>(hop.published - prev) * 1e-3;
        if (s.last_us > s.max_us) s.max_us = s.last_us;
        ++s.count;
      }
      prev = hop.published;
    }
    any = true;
  }
  return any;
}

bool StackView::is_active(const std::string& name, std::uint64_t now_ns,
                          std::uint64_t max_age_ns) const {
  const auto it = services_.find(name);
  if (it == services_.end() || now_ns - it->second.received_ns > max_age_ns) return false;
  return it->second.health.state == msg::LifecycleState::LIFECYCLE_ACTIVE;
}

std::string state_text(const msg::ServiceHealth& h) {
  std::string s;
  switch (h.state) {
    case msg::LifecycleState::LIFECYCLE_UNCONFIGURED:
      s = "unconfigured";
      break;
    case msg::LifecycleState::LIFECYCLE_INACTIVE:
      s = "inactive";
      break;
    case msg::LifecycleState::LIFECYCLE_ACTIVE:
      s = "active";
      break;
    case msg::LifecycleState::LIFECYCLE_FINALIZED:
      s = "finalized";
      break;
  }
  if (h.degraded) s += "+degraded";
  return s;
}

}  // namespace pendant::ctl
