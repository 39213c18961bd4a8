#include "pendant/service/health_reporter.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "pendant/rt/clock.hpp"

namespace pendant::service {

namespace {
msg::LifecycleState to_wire(rt::LifecycleState s) noexcept {
  switch (s) {
    case rt::LifecycleState::kUnconfigured:
      return msg::LifecycleState::LIFECYCLE_UNCONFIGURED;
    case rt::LifecycleState::kInactive:
      return msg::LifecycleState::LIFECYCLE_INACTIVE;
    case rt::LifecycleState::kActive:
      return msg::LifecycleState::LIFECYCLE_ACTIVE;
    case rt::LifecycleState::kFinalized:
      return msg::LifecycleState::LIFECYCLE_FINALIZED;
  }
  return msg::LifecycleState::LIFECYCLE_UNCONFIGURED;
}
}  // namespace

HealthReporter::HealthReporter(dds::Participant& participant, std::string_view instance_name,
                               double rate_hz)
    : writer_(participant.create_writer<msg::ServiceHealth>("diagnostics")), period_ns_(0) {
  if (!(rate_hz > 0.0 && rate_hz <= 100.0)) {
    throw std::invalid_argument("health rate " + std::to_string(rate_hz) +
                                " Hz: must be in (0, 100]");
  }
  period_ns_ = static_cast<std::uint64_t>(std::llround(1e9 / rate_hz));
  copy_text(report_.service_name, instance_name);
}

void HealthReporter::add_counter(std::string_view name, const std::uint64_t* value) {
  if (counter_count_ >= kMaxCounters) {
    throw std::length_error("health report of " + std::string(text_of(report_.service_name)) +
                            ": more than " + std::to_string(kMaxCounters) + " counters");
  }
  const auto i = static_cast<std::size_t>(counter_count_++);
  copy_text(report_.counters[i].name, name);
  values_[i] = value;
  report_.counter_count = static_cast<std::uint32_t>(counter_count_);
}

void HealthReporter::tick(std::uint64_t now_ns) noexcept {
  if (last_tick_ns_ != 0 && now_ns > last_tick_ns_) {
    const std::uint64_t gap = now_ns - last_tick_ns_;
    if (gap > max_tick_gap_ns_) max_tick_gap_ns_ = gap;
  }
  last_tick_ns_ = now_ns;
  ++ticks_in_period_;
}

void HealthReporter::set_error(std::string_view text) noexcept {
  copy_text(report_.last_error, text);
  degraded_ = true;
}

void HealthReporter::maybe_publish(rt::LifecycleState state, std::uint64_t now_ns) noexcept {
  if (last_publish_ns_ == 0 || now_ns - last_publish_ns_ >= period_ns_) publish(state, now_ns);
}

void HealthReporter::publish(rt::LifecycleState state, std::uint64_t now_ns) noexcept {
  const double window_s =
      last_publish_ns_ == 0 ? 0.0 : static_cast<double>(now_ns - last_publish_ns_) * 1e-9;
  report_.loop_rate_hz = window_s > 0.0 ? static_cast<double>(ticks_in_period_) / window_s : 0.0;
  report_.loop_period_max_s = static_cast<double>(max_tick_gap_ns_) * 1e-9;
  report_.state = to_wire(state);
  report_.degraded = degraded_;
  for (int i = 0; i < counter_count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    report_.counters[k].value = *values_[k];
  }
  report_.header.timestamp_sample = now_ns;
  report_.header.timestamp = rt::monotonic_ns();
  report_.header.seq = seq_++;
  writer_.write(report_);
  last_publish_ns_ = now_ns;
  ticks_in_period_ = 0;
  max_tick_gap_ns_ = 0;
}

}  // namespace pendant::service
