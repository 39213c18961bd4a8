#include "px4_source.hpp"

#include "pendant/rt/clock.hpp"
#include "pendant/service/message_header.hpp"

namespace pendant::imu_ingest {

using dds::Px4Direction;
using ingest::Verdict;

Px4Source::Px4Source(dds::Participant& participant, dds::WaitSet& waitset,
                     const ingest::IngestParams& params, const ingest::Px4IngestConfig& config,
                     const dds::Px4TopicOptions& topics)
    : ingest_(params, config.clock) {
  attitude_ = participant.create_reader<msg::px4::VehicleAttitude>(
      "px4_out", dds::px4_topic(topics, Px4Direction::kOut, "vehicle_attitude"));
  rate_ = participant.create_reader<msg::px4::VehicleAngularVelocity>(
      "px4_out", dds::px4_topic(topics, Px4Direction::kOut, "vehicle_angular_velocity"));
  odometry_ = participant.create_reader<msg::px4::VehicleOdometry>(
      "px4_out", dds::px4_topic(topics, Px4Direction::kOut, "vehicle_odometry"));
  waitset.attach(attitude_);
  waitset.attach(rate_);
  waitset.attach(odometry_);
}

void Px4Source::drain(Sink& sink) noexcept {
  std::size_t n_att = 0;
  std::size_t n_odo = 0;
  do {
    // Rates first: each attitude sample takes the newest rate close to it in time.
    msg::px4::VehicleAngularVelocity r;
    while (rate_.take(r)) {
      ingest::Px4AngularVelocity in;
      in.timestamp_us = r.timestamp;
      in.timestamp_sample_us = r.timestamp_sample;
      in.xyz = r.xyz;
      ingest_.on_angular_velocity(in, rt::monotonic_ns());
    }
    n_att = 0;
    n_odo = 0;
    while (n_att < kPending && attitude_.take(att_[n_att])) ++n_att;
    while (n_odo < kPending && odometry_.take(odo_[n_odo])) ++n_odo;
    // Out in PX4 sample-time order (one clock for both), as the estimator needs (imu_ingest_node).
    std::size_t i = 0;
    std::size_t j = 0;
    while (i < n_att || j < n_odo) {
      const bool attitude_next =
          j == n_odo || (i < n_att && att_[i].timestamp_sample <= odo_[j].timestamp_sample);
      if (attitude_next) {
        on_attitude(att_[i++], sink);
      } else {
        on_odometry(odo_[j++], sink);
      }
    }
  } while (n_att == kPending || n_odo == kPending);
}

void Px4Source::on_attitude(const msg::px4::VehicleAttitude& in, Sink& sink) noexcept {
  ingest::Px4Attitude a;
  a.timestamp_us = in.timestamp;
  a.timestamp_sample_us = in.timestamp_sample;
  a.q = in.q;
  a.quat_reset_counter = in.quat_reset_counter;
  const auto out = ingest_.on_attitude(a, rt::monotonic_ns());
  if (out.verdict != Verdict::kAccepted) return;
  msg::SampleHeader sensor = service::source_header(out.sample.t_sample_ns, in.timestamp_sample);
  sensor.timestamp = out.published_ns;
  msg::Measurement m{};
  m.header = service::derived_header(sensor, 0);
  m.orientation_available = true;
  m.angular_rate_available = out.rate_available;
  m.orientation_timestamp_sample = out.sample.t_sample_ns;
  m.angular_rate_timestamp_sample = out.rate_t_sample_ns;
  const auto& q = out.sample.q_wb;
  m.quaternion_wb = {q.w(), q.x(), q.y(), q.z()};
  m.angular_rate_b = {out.sample.rate_b.x(), out.sample.rate_b.y(), out.sample.rate_b.z()};
  sink.publish(m);
}

void Px4Source::on_odometry(const msg::px4::VehicleOdometry& in, Sink& sink) noexcept {
  ingest::Px4Odometry o;
  o.timestamp_us = in.timestamp;
  o.timestamp_sample_us = in.timestamp_sample;
  o.pose_frame = in.pose_frame;
  o.q = in.q;
  o.velocity_frame = in.velocity_frame;
  o.velocity = in.velocity;
  o.reset_counter = in.reset_counter;
  const auto out = ingest_.on_odometry(o, rt::monotonic_ns());
  if (out.verdict != Verdict::kAccepted || out.unsupported_frame) return;
  msg::SampleHeader sensor = service::source_header(out.sample.t_sample_ns, in.timestamp_sample);
  sensor.timestamp = out.published_ns;
  msg::Measurement m{};
  m.header = service::derived_header(sensor, 0);
  m.velocity_available = true;
  m.velocity_timestamp_sample = out.sample.t_sample_ns;
  m.velocity_w = {out.sample.v_w.x(), out.sample.v_w.y(), out.sample.v_w.z()};
  sink.publish(m);
}

}  // namespace pendant::imu_ingest
