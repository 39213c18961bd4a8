#include "px4_fc.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pendant/motor/motor_model.hpp"
#include "pendant/rt/clock.hpp"

namespace pendant::plant_sim {

using dds::Px4Direction;

namespace {
std::uint64_t realtime_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000ULL;
}
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double rank = p / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (rank - static_cast<double>(lo));
}
dds::ParticipantOptions fc_participant(dds::ParticipantOptions o, dds::Vendor vendor) {
  o.vendor = vendor;
  o.name = "px4_fc";
  return o;
}
}  // namespace

Px4FlightController::Px4FlightController(const dds::ParticipantOptions& base,
                                         const Px4FcOptions& options, int rotors,
                                         double max_thrust_n, double time_constant_s,
                                         std::size_t trace_capacity)
    : options_(options),
      rotors_(rotors),
      max_thrust_n_(max_thrust_n),
      time_constant_s_(time_constant_s),
      mono0_ns_(rt::monotonic_ns()),
      realtime0_us_(realtime_us()),
      participant_(fc_participant(base, options.vendor)) {
  const auto& t = options_.topics;
  attitude_ = participant_.create_writer<msg::px4::VehicleAttitude>(
      "px4_out", {}, dds::px4_topic(t, Px4Direction::kOut, "vehicle_attitude"));
  rate_ = participant_.create_writer<msg::px4::VehicleAngularVelocity>(
      "px4_out", {}, dds::px4_topic(t, Px4Direction::kOut, "vehicle_angular_velocity"));
  odometry_ = participant_.create_writer<msg::px4::VehicleOdometry>(
      "px4_out", {}, dds::px4_topic(t, Px4Direction::kOut, "vehicle_odometry"));
  motors_ = participant_.create_reader<msg::px4::ActuatorMotors>(
      "px4_in", dds::px4_topic(t, Px4Direction::kIn, "actuator_motors"));
  mode_ = participant_.create_reader<msg::px4::OffboardControlMode>(
      "px4_in", dds::px4_topic(t, Px4Direction::kIn, "offboard_control_mode"));
  trace_published_.reserve(trace_capacity);
  trace_received_.reserve(trace_capacity);
}

std::uint64_t Px4FlightController::px4_us(std::uint64_t mono_ns, double t_run_s) const noexcept {
  const double elapsed_us =
      static_cast<double>(mono_ns - mono0_ns_) * 1e-3 * (1.0 + options_.clock_drift_ppm * 1e-6);
  double us = static_cast<double>(realtime0_us_) + elapsed_us + options_.clock_offset_s * 1e6;
  for (const auto& [at_s, step_s] : options_.clock_steps) {
    if (t_run_s >= at_s) us += step_s * 1e6;
  }
  return us > 0.0 ? static_cast<std::uint64_t>(us) : 0;
}

void Px4FlightController::publish_attitude(std::uint64_t sample_ns, double t_run_s,
                                           const Eigen::Quaterniond& q_ned_frd,
                                           const Eigen::Vector3d& w_frd) noexcept {
  const std::uint64_t sample_us = px4_us(sample_ns, t_run_s);
  msg::px4::VehicleAngularVelocity r{};
  r.timestamp_sample = sample_us;
  r.xyz = {static_cast<float>(w_frd.x()), static_cast<float>(w_frd.y()),
           static_cast<float>(w_frd.z())};
  r.timestamp = px4_us(rt::monotonic_ns(), t_run_s);
  rate_.write(r);
  msg::px4::VehicleAttitude a{};
  a.timestamp_sample = sample_us;
  a.q = {static_cast<float>(q_ned_frd.w()), static_cast<float>(q_ned_frd.x()),
         static_cast<float>(q_ned_frd.y()), static_cast<float>(q_ned_frd.z())};
  a.quat_reset_counter = quat_reset_counter_;
  const std::uint64_t now = rt::monotonic_ns();
  a.timestamp = px4_us(now, t_run_s);
  if (attitude_.write(a)) {
    ++counters_.attitude_published;
    if (trace_published_.size() < trace_published_.capacity())
      trace_published_.push_back({sample_us, now});
  }
}

void Px4FlightController::publish_odometry(std::uint64_t sample_ns, double t_run_s,
                                           const Eigen::Vector3d& v_ned,
                                           const Eigen::Quaterniond& q_ned_frd,
                                           const Eigen::Vector3d& w_frd) noexcept {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  msg::px4::VehicleOdometry o{};
  o.timestamp_sample = px4_us(sample_ns, t_run_s);
  o.pose_frame = 1;                 // NED
  o.position = {kNaN, kNaN, kNaN};  // no position sensor on the platform
  o.q = {static_cast<float>(q_ned_frd.w()), static_cast<float>(q_ned_frd.x()),
         static_cast<float>(q_ned_frd.y()), static_cast<float>(q_ned_frd.z())};
  o.velocity_frame = 1;  // NED
  o.velocity = {static_cast<float>(v_ned.x()), static_cast<float>(v_ned.y()),
                static_cast<float>(v_ned.z())};
  o.angular_velocity = {static_cast<float>(w_frd.x()), static_cast<float>(w_frd.y()),
                        static_cast<float>(w_frd.z())};
  o.position_variance = {kNaN, kNaN, kNaN};
  o.orientation_variance = {1e-4F, 1e-4F, 1e-4F};
  o.velocity_variance = {1e-3F, 1e-3F, 1e-3F};
  o.timestamp = px4_us(rt::monotonic_ns(), t_run_s);
  if (odometry_.write(o)) ++counters_.odometry_published;
}

void Px4FlightController::step(std::uint64_t now_ns, double dt_s) noexcept {
  msg::px4::OffboardControlMode h;
  while (mode_.take(h)) {
    ++counters_.heartbeats_rx;
    if (h.direct_actuator) last_heartbeat_ns_ = now_ns;
  }
  const bool engaged =
      last_heartbeat_ns_ != 0 &&
      static_cast<double>(now_ns - last_heartbeat_ns_) * 1e-9 <= options_.offboard_timeout_s;
  if (engaged && !offboard_) ++counters_.offboard_entries;
  if (!engaged && offboard_) ++counters_.offboard_losses;
  offboard_ = engaged;
  if (!offboard_) command_n_.fill(0.0);  // offboard lost: the motors stop

  msg::px4::ActuatorMotors m;
  while (motors_.take(m)) {
    ++counters_.motors_rx;
    bool all_nan = true;
    for (const float u : m.control) all_nan = all_nan && std::isnan(u);
    if (all_nan) ++counters_.motors_nan;
    if (!offboard_) continue;
    ++counters_.motors_applied;
    for (int i = 0; i < rotors_; ++i) {
      const float u = m.control[static_cast<std::size_t>(i)];
      // NaN: stop; below 0 on a non-reversible motor: PX4 maps it to NaN, i.e. stop.
      command_n_[static_cast<std::size_t>(i)] =
          std::isnan(u) || u < 0.0F ? 0.0 : motor::thrust_from_throttle(u, max_thrust_n_);
    }
    if (!all_nan && trace_received_.size() < trace_received_.capacity())
      trace_received_.push_back({m.timestamp_sample, rt::monotonic_ns()});
  }
  const double a = std::min(1.0, dt_s / time_constant_s_);
  for (int i = 0; i < rotors_; ++i) {
    auto& f = thrust_n_[static_cast<std::size_t>(i)];
    f += (command_n_[static_cast<std::size_t>(i)] - f) * a;
  }
}

std::vector<std::pair<std::uint64_t, double>> Px4FlightController::latency() const {
  // By PX4 sample time; a clock stepped back repeats sample times, so among equal ones the answer
  // belongs to the latest publish before it was received.
  std::vector<Published> pub = trace_published_;
  std::stable_sort(pub.begin(), pub.end(), [](const Published& a, const Published& b) {
    return a.sample_us < b.sample_us;
  });
  std::vector<std::pair<std::uint64_t, double>> out;
  out.reserve(trace_received_.size());
  std::uint64_t last = 0;
  for (const auto& r : trace_received_) {
    if (r.sample_us == last) continue;  // the first answer to a sample counts
    const auto [lo, hi] = std::equal_range(
        pub.begin(), pub.end(), Published{r.sample_us, 0},
        [](const Published& a, const Published& b) { return a.sample_us < b.sample_us; });
    const Published* best = nullptr;
    for (auto it = lo; it != hi; ++it) {
      if (it->published_ns <= r.received_ns) best = &*it;  // publish order within equal times
    }
    if (best == nullptr) continue;
    last = r.sample_us;
    out.emplace_back(r.sample_us, static_cast<double>(r.received_ns - best->published_ns) * 1e-3);
  }
  return out;
}

bool Px4FlightController::trace_full() const noexcept {
  return trace_published_.size() == trace_published_.capacity() ||
         trace_received_.size() == trace_received_.capacity();
}

nlohmann::json Px4FlightController::report() const {
  const auto lat = latency();
  std::vector<double> us;
  us.reserve(lat.size());
  for (const auto& l : lat) us.push_back(l.second);
  const auto& c = counters_;
  return {{"latency",
           {{"definition",
             "vehicle_attitude written by the simulated PX4 -> the ActuatorMotors "
             "naming its timestamp_sample received back, plant_sim's CLOCK_MONOTONIC"},
            {"samples", us.size()},
            {"p50_us", percentile(us, 50)},
            {"p90_us", percentile(us, 90)},
            {"p99_us", percentile(us, 99)},
            {"max_us", us.empty() ? 0.0 : *std::max_element(us.begin(), us.end())}}},
          {"vendor", std::string(dds::to_string(options_.vendor))},
          {"clock_offset_s", options_.clock_offset_s},
          {"clock_drift_ppm", options_.clock_drift_ppm},
          {"clock_steps", options_.clock_steps.size()},
          {"attitude_published", c.attitude_published},
          {"odometry_published", c.odometry_published},
          {"motors_rx", c.motors_rx},
          {"motors_applied", c.motors_applied},
          {"motors_nan", c.motors_nan},
          {"heartbeats_rx", c.heartbeats_rx},
          {"offboard_entries", c.offboard_entries},
          {"offboard_losses", c.offboard_losses},
          {"trace_full", trace_full()}};
}

}  // namespace pendant::plant_sim
