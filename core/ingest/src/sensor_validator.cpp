#include "pendant/ingest/sensor_validator.hpp"

#include <cmath>
#include <string>

namespace pendant::ingest {

std::string_view to_string(Verdict v) noexcept {
  switch (v) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kNonFinite:
      return "non_finite";
    case Verdict::kNotUnitQuaternion:
      return "not_unit_quaternion";
    case Verdict::kOutOfRange:
      return "out_of_range";
    case Verdict::kDuplicate:
      return "duplicate";
    case Verdict::kTimeWentBackwards:
      return "time_backwards";
    case Verdict::kStale:
      return "stale";
    case Verdict::kFromFuture:
      return "from_future";
  }
  return "?";
}

std::string validate(const IngestParams& p) {
  auto bad = [](double v) { return !std::isfinite(v) || v <= 0.0; };
  if (bad(p.max_rate_radps))
    return "max_rate_radps: " + std::to_string(p.max_rate_radps) + ": must be > 0";
  if (bad(p.max_speed_mps))
    return "max_speed_mps: " + std::to_string(p.max_speed_mps) + ": must be > 0";
  if (bad(p.quaternion_norm_tolerance) || p.quaternion_norm_tolerance >= 0.5) {
    return "quaternion_norm_tolerance: " + std::to_string(p.quaternion_norm_tolerance) +
           ": must be in (0, 0.5)";
  }
  if (p.attitude_stale_ns == 0) return "attitude_stale_ms: 0: must be > 0";
  if (p.velocity_stale_ns == 0) return "velocity_stale_ms: 0: must be > 0";
  return {};
}

std::uint64_t SensorCounters::rejected() const noexcept {
  std::uint64_t sum = 0;
  for (std::size_t i = 1; i < by_verdict.size(); ++i) sum += by_verdict[i];
  return sum;
}

std::uint64_t SensorValidator::stale_limit(Sensor s) const noexcept {
  return s == Sensor::kAttitude ? params_.attitude_stale_ns : params_.velocity_stale_ns;
}

Verdict SensorValidator::check_timing(Sensor s, std::uint64_t t_sample_ns, std::uint32_t seq,
                                      std::uint64_t now_ns) const noexcept {
  const Last& last = last_[index(s)];
  if (last.valid) {
    if (t_sample_ns == last.t_sample_ns || seq == last.seq) return Verdict::kDuplicate;
    if (t_sample_ns < last.t_sample_ns) return Verdict::kTimeWentBackwards;
  }
  if (t_sample_ns > now_ns + params_.max_future_ns) return Verdict::kFromFuture;
  if (now_ns > t_sample_ns && now_ns - t_sample_ns > stale_limit(s)) return Verdict::kStale;
  return Verdict::kAccepted;
}

Verdict SensorValidator::record(Sensor s, Verdict v, std::uint64_t t_sample_ns,
                                std::uint32_t seq) noexcept {
  ++counters_[index(s)].by_verdict[static_cast<std::size_t>(v)];
  if (v == Verdict::kAccepted) last_[index(s)] = Last{true, t_sample_ns, seq};
  return v;
}

Verdict SensorValidator::check(AttitudeSample& sample, std::uint64_t now_ns) noexcept {
  constexpr Sensor s = Sensor::kAttitude;
  const auto& c = sample.q_wb.coeffs();
  if (!c.allFinite() || !sample.rate_b.allFinite()) return record(s, Verdict::kNonFinite, 0, 0);
  if (std::abs(c.norm() - 1.0) > params_.quaternion_norm_tolerance) {
    return record(s, Verdict::kNotUnitQuaternion, 0, 0);
  }
  if (sample.rate_b.norm() > params_.max_rate_radps) return record(s, Verdict::kOutOfRange, 0, 0);
  const Verdict timing = check_timing(s, sample.t_sample_ns, sample.seq, now_ns);
  if (timing == Verdict::kAccepted) sample.q_wb.normalize();
  return record(s, timing, sample.t_sample_ns, sample.seq);
}

Verdict SensorValidator::check(const VelocitySample& sample, std::uint64_t now_ns) noexcept {
  constexpr Sensor s = Sensor::kVelocity;
  if (!sample.v_w.allFinite()) return record(s, Verdict::kNonFinite, 0, 0);
  if (sample.v_w.norm() > params_.max_speed_mps) return record(s, Verdict::kOutOfRange, 0, 0);
  return record(s, check_timing(s, sample.t_sample_ns, sample.seq, now_ns), sample.t_sample_ns,
                sample.seq);
}

bool SensorValidator::available(Sensor s, std::uint64_t now_ns) const noexcept {
  const Last& last = last_[index(s)];
  if (!last.valid) return false;
  return now_ns <= last.t_sample_ns || now_ns - last.t_sample_ns <= stale_limit(s);
}

}  // namespace pendant::ingest
