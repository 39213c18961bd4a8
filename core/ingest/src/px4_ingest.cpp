#include "pendant/ingest/px4_ingest.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "pendant/ingest/frames.hpp"

namespace pendant::ingest {

Px4Ingest::Px4Ingest(const IngestParams& params, const Px4ClockParams& clock)
    : validator_(params), clock_(clock) {
  if (const auto e = validate(params); !e.empty()) throw std::invalid_argument("ingest: " + e);
}

Px4AttitudeOut Px4Ingest::on_attitude(const Px4Attitude& in, std::uint64_t now_ns) noexcept {
  clock_.update(in.timestamp_us, now_ns);
  if (have_quat_counter_ && in.quat_reset_counter != quat_counter_) ++counters_.quat_resets;
  have_quat_counter_ = true;
  quat_counter_ = in.quat_reset_counter;

  Px4AttitudeOut out;
  out.published_ns = map(in.timestamp_us);
  AttitudeSample& s = out.sample;
  s.t_sample_ns = map(in.timestamp_sample_us);
  s.seq = static_cast<std::uint32_t>(in.timestamp_sample_us);
  s.q_wb = attitude_fc_to_model(
      Eigen::Quaterniond(static_cast<double>(in.q[0]), static_cast<double>(in.q[1]),
                         static_cast<double>(in.q[2]), static_cast<double>(in.q[3])));
  // The newest rate sample close enough in time to this attitude sample.
  const std::uint64_t limit = validator_.params().attitude_stale_ns;
  const std::uint64_t gap =
      rate_t_ns_ > s.t_sample_ns ? rate_t_ns_ - s.t_sample_ns : s.t_sample_ns - rate_t_ns_;
  out.rate_available = have_rate_ && gap <= limit;
  s.rate_b = out.rate_available ? rate_b_ : Eigen::Vector3d::Zero();
  out.rate_t_sample_ns = out.rate_available ? rate_t_ns_ : 0;
  out.verdict = validator_.check(s, now_ns);
  if (out.verdict == Verdict::kAccepted && !out.rate_available) ++counters_.rate_missing;
  return out;
}

void Px4Ingest::on_angular_velocity(const Px4AngularVelocity& in, std::uint64_t now_ns) noexcept {
  clock_.update(in.timestamp_us, now_ns);
  const Eigen::Vector3d w_frd = Eigen::Vector3f(in.xyz[0], in.xyz[1], in.xyz[2]).cast<double>();
  const std::uint64_t t = map(in.timestamp_sample_us);
  const bool repeated = have_rate_ && in.timestamp_sample_us <= rate_px4_us_ &&
                        clock_.counters().jumps == rate_jumps_seen_;
  if (!w_frd.allFinite() || w_frd.norm() > validator_.params().max_rate_radps || repeated) {
    ++counters_.rate_rejected;
    return;
  }
  have_rate_ = true;
  rate_px4_us_ = in.timestamp_sample_us;
  rate_jumps_seen_ = clock_.counters().jumps;
  rate_t_ns_ = t;
  rate_b_ = flip_yz(w_frd);
  ++counters_.rate_accepted;
}

Px4VelocityOut Px4Ingest::on_odometry(const Px4Odometry& in, std::uint64_t now_ns) noexcept {
  clock_.update(in.timestamp_us, now_ns);
  if (have_odom_counter_ && in.reset_counter != odom_counter_) ++counters_.odometry_resets;
  have_odom_counter_ = true;
  odom_counter_ = in.reset_counter;

  Px4VelocityOut out;
  out.published_ns = map(in.timestamp_us);
  VelocitySample& s = out.sample;
  s.t_sample_ns = map(in.timestamp_sample_us);
  s.seq = static_cast<std::uint32_t>(in.timestamp_sample_us);
  Eigen::Vector3d v =
      Eigen::Vector3f(in.velocity[0], in.velocity[1], in.velocity[2]).cast<double>();
  if (in.velocity_frame == kPx4VelocityFrameBodyFrd && in.pose_frame == kPx4PoseFrameNed) {
    const Eigen::Quaterniond q_ned_frd =
        Eigen::Quaternionf(in.q[0], in.q[1], in.q[2], in.q[3]).cast<double>();
    // A non-finite or non-unit q makes v non-finite or is caught by the range check below only if
    // large: check it here like an attitude sample's.
    const double n = q_ned_frd.coeffs().norm();
    if (!(std::abs(n - 1.0) <= validator_.params().quaternion_norm_tolerance)) {
      v = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    } else {
      v = q_ned_frd.normalized() * v;
    }
  } else if (in.velocity_frame != kPx4VelocityFrameNed) {
    ++counters_.unsupported_frame;
    out.unsupported_frame = true;
    out.verdict = Verdict::kOutOfRange;
    return out;
  }
  s.v_w = flip_yz(v);  // NED -> W
  out.verdict = validator_.check(s, now_ns);
  return out;
}

}  // namespace pendant::ingest
