#include "imu_ingest_node.hpp"

#include <chrono>

#include "pendant/ingest/ingest_config.hpp"
#include "pendant/ingest/measurement_wire.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/service/message_header.hpp"

namespace pendant::imu_ingest {

using ingest::Sensor;
using ingest::Verdict;

void ImuIngestNode::add_options(CLI::App& app) {
  app.add_option("--fc", fc_cli_,
                 "flight controller input: stack (Pendant's sensor topics) or px4 (PX4 over "
                 "uXRCE-DDS); overrides ingest.source")
      ->check(CLI::IsMember({"stack", "px4"}));
  dds::add_px4_cli_options(app, px4_topics_cli_);
}

void ImuIngestNode::configure_node(const config::ConfigNode& root) {
  const auto ingest_node = root.child("ingest");
  const auto params = ingest::load_ingest_params(ingest_node);
  const bool px4 = fc_cli_.empty()
                       ? ingest::load_ingest_source(ingest_node) == ingest::IngestSource::kPx4
                       : fc_cli_ == "px4";
  if (px4) {
    // Config first, the command line on top (a namespace or version given there wins).
    const auto c = ingest::load_px4_ingest_config(ingest_node);
    dds::Px4TopicOptions topics;
    topics.ns = px4_topics_cli_.ns.empty() ? c.ns : px4_topics_cli_.ns;
    topics.versions = c.versions;
    for (const auto& [name, v] : px4_topics_cli_.versions) topics.versions[name] = v;
    px4_.emplace(participant(), waitset(), params, c, topics);
  } else {
    validator_.emplace(params);
    attitude_ = participant().create_reader<msg::Attitude>("sensor");
    velocity_ = participant().create_reader<msg::Velocity>("sensor");
    if (chain_head()) {  // pendant-composed --chain: on the vendor's thread (service_node.hpp)
      run_on_delivery(attitude_);
      run_on_delivery(velocity_);
    } else {
      waitset().attach(attitude_);
      waitset().attach(velocity_);
    }
  }
  measurement_ = participant().create_writer<msg::Measurement>("stream");
  auto& h = health();
  h.add_counter("attitude_ok", &accepted_attitude_);
  h.add_counter("velocity_ok", &accepted_velocity_);
  h.add_counter("non_finite", &rejected_non_finite_);
  h.add_counter("out_of_range", &rejected_out_of_range_);
  h.add_counter("not_unit_quat", &rejected_not_unit_);
  h.add_counter("duplicate", &rejected_duplicate_);
  h.add_counter("time_backwards", &rejected_backwards_);
  h.add_counter("stale", &rejected_stale_);
  h.add_counter("from_future", &rejected_future_);
  h.add_counter("published", &published_);
  h.add_counter("publish_failed", &publish_failures_);
  h.add_counter("unavailable", &unavailable_events_);
  if (px4_) {
    h.add_counter("px4_clock_jumps", &px4_clock_jumps_);
    h.add_counter("px4_clock_outliers", &px4_clock_outliers_);
    h.add_counter("px4_resets", &px4_resets_);
    h.add_counter("px4_refused", &px4_refused_);
  }
}

void ImuIngestNode::spin_once(dds::WaitSet& waitset) {
  waitset.wait(std::chrono::milliseconds(20));
}

void ImuIngestNode::process_pending() {
  if (px4_) {
    px4_->drain(*this);
    const std::uint64_t now = rt::monotonic_ns();
    health().tick(now);
    update_health(now);
    return;
  }
  // Both sensors' pending samples go out in sample-time order: the EKF rejects a measurement
  // stamped before its filter time, so after a late wake-up a velocity sample must not follow a
  // newer attitude sample. Batches of at most kPending each (the readers' history depth).
  std::size_t n_att = 0;
  std::size_t n_vel = 0;
  do {
    n_att = 0;
    n_vel = 0;
    while (n_att < kPending && attitude_.take(pending_att_[n_att])) ++n_att;
    while (n_vel < kPending && velocity_.take(pending_vel_[n_vel])) ++n_vel;
    std::size_t i = 0;
    std::size_t j = 0;
    while (i < n_att || j < n_vel) {
      const std::uint64_t now = rt::monotonic_ns();
      const bool attitude_next =
          j == n_vel || (i < n_att && pending_att_[i].header.timestamp_sample <=
                                          pending_vel_[j].header.timestamp_sample);
      if (attitude_next) {
        on_attitude(pending_att_[i++], now);
        health().tick(now);
      } else {
        on_velocity(pending_vel_[j++], now);
      }
    }
  } while (n_att == kPending || n_vel == kPending);
  update_health(rt::monotonic_ns());
}

void ImuIngestNode::on_attitude(const msg::Attitude& in, std::uint64_t now_ns) noexcept {
  auto m = ingest::measure(*validator_, in, now_ns);
  if (!m) return;
  m->header = service::derived_header(in.header, 0);
  publish(*m);
}

void ImuIngestNode::on_velocity(const msg::Velocity& in, std::uint64_t now_ns) noexcept {
  auto m = ingest::measure(*validator_, in, now_ns);
  if (!m) return;
  m->header = service::derived_header(in.header, 0);
  publish(*m);
}

void ImuIngestNode::publish(msg::Measurement& m) noexcept {
  // Inactive: validate and count, publish nothing (lifecycle.hpp).
  if (state() != rt::LifecycleState::kActive) return;
  m.rejected_count = ingest::rejected_count(active_validator());
  m.header.seq = seq_++;
  m.header.timestamp = rt::monotonic_ns();
  if (measurement_.write(m)) {
    ++published_;
  } else {
    ++publish_failures_;
  }
}

void ImuIngestNode::update_health(std::uint64_t now_ns) noexcept {
  const ingest::SensorValidator& validator = active_validator();
  const auto& a = validator.counters(Sensor::kAttitude).by_verdict;
  const auto& v = validator.counters(Sensor::kVelocity).by_verdict;
  auto sum = [&](Verdict verdict) {
    const auto i = static_cast<std::size_t>(verdict);
    return a[i] + v[i];
  };
  accepted_attitude_ = a[0];
  accepted_velocity_ = v[0];
  rejected_non_finite_ = sum(Verdict::kNonFinite);
  rejected_out_of_range_ = sum(Verdict::kOutOfRange);
  rejected_not_unit_ = sum(Verdict::kNotUnitQuaternion);
  rejected_duplicate_ = sum(Verdict::kDuplicate);
  rejected_backwards_ = sum(Verdict::kTimeWentBackwards);
  rejected_stale_ = sum(Verdict::kStale);
  rejected_future_ = sum(Verdict::kFromFuture);

  if (px4_) {
    const auto& c = px4_->ingest().counters();
    px4_clock_jumps_ = px4_->ingest().clock().counters().jumps;
    px4_clock_outliers_ = px4_->ingest().clock().counters().outliers;
    px4_resets_ = c.quat_resets + c.odometry_resets;
    px4_refused_ = c.unsupported_frame + c.rate_rejected;
  }
  const bool att = validator.available(Sensor::kAttitude, now_ns);
  const bool vel = validator.available(Sensor::kVelocity, now_ns);
  if ((attitude_available_ && !att) || (velocity_available_ && !vel)) ++unavailable_events_;
  attitude_available_ = att;
  velocity_available_ = vel;
  if (!att || !vel) {
    health().set_error(!att && !vel ? "attitude and velocity unavailable (stale or missing)"
                       : !att       ? "attitude unavailable (stale or missing)"
                                    : "velocity unavailable (stale or missing)");
  } else {
    health().set_degraded(false);
  }
}

}  // namespace pendant::imu_ingest
