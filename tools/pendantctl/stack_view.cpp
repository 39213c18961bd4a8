#include "stack_view.hpp"

#include <algorithm>

#include "pendant/rt/clock.hpp"
#include "pendant/service/health_reporter.hpp"

namespace pendant::ctl {

using service::text_of;

StackView::StackView(dds::Participant& participant)
    : health_reader_(participant.create_reader<msg::ServiceHealth>("diagnostics")),
      active_reader_(participant.create_reader<msg::ActiveController>("state")),
      esc_reader_(participant.create_reader<msg::EscTelemetry>("diagnostics")),
      thrust_reader_(participant.create_reader<msg::MotorThrusts>("stream")),
      measurement_reader_(participant.create_reader<msg::Measurement>("stream")),
      estimate_reader_(participant.create_reader<msg::JointStateEstimate>("stream")),
      wrench_reader_(participant.create_reader<msg::WrenchCommand>("command")) {}

void StackView::add_age(const char* stage, const msg::SampleHeader& h) {
  if (h.source_timestamp_sample == 0 || h.timestamp < h.source_timestamp_sample) return;
  auto& s = hops_[stage];
  s.last_us = static_cast<double>(h.timestamp - h.source_timestamp_sample) * 1e-3;
  s.max_us = std::max(s.max_us, s.last_us);
  s.sum_us += s.last_us;
  ++s.count;
}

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
    esc_received_ns_ = now;
    any = true;
  }
  msg::MotorThrusts m;
  while (thrust_reader_.take(m)) {
    thrusts_ = m;
    if (m.zero_reason == msg::ZeroReason::ZERO_NONE)
      add_age("4 esc_output", m.header);  // keepalive zeros have no sample
    any = true;
  }
  msg::Measurement meas;
  while (measurement_reader_.take(meas)) {
    add_age("1 ingest", meas.header);
    any = true;
  }
  msg::JointStateEstimate est;
  while (estimate_reader_.take(est)) {
    add_age("2 estimator", est.header);
    any = true;
  }
  msg::WrenchCommand w;
  while (wrench_reader_.take(w)) {
    add_age("3 controller", w.header);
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
