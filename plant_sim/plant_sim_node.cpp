#include "plant_sim_node.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pendant/config/number_list.hpp"
#include "pendant/ingest/frames.hpp"
#include "pendant/model/model_config.hpp"
#include "pendant/motor/motor_model.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/sensors/sensor_config.hpp"
#include "pendant/service/message_header.hpp"
#include "pendant/service/platform_option.hpp"

namespace pendant::plant_sim {

using service::text_of;

namespace {

constexpr std::uint64_t kOverrunNs = 50'000'000;  // later than this: slip the schedule
constexpr double kPaperInitialQ[5] = {0.15, 0.2, 0.2, 0.0, 0.0};  // paper, section V-A

nlohmann::json to_json(const model::Vector5d& v) {
  return std::vector<double>(v.data(), v.data() + 5);
}

}  // namespace

void PlantSimNode::add_options(CLI::App& app) {
  service::add_platform_option(app, platform_cli_);
  app.add_option(
      "--can", can_cli_,
      "CAN interface (overrides services.plant_sim.can_interface); 'none': DDS only, the "
      "thrusts esc_output reports act directly");
  app.add_option("--initial", initial_cli_,
                 "q1,...,q5 in rad (default plant_sim.initial_q, else the paper's)");
  app.add_option(
      "--disturbance", disturbance_cli_,
      "t_s,duration_s,Fx,Fy,Fz,Mx,My,Mz: a body wrench over simulated time (repeatable)");
  app.add_option("--seed", seed_, "sensor noise seed (overrides services.plant_sim.seed)");
  app.add_option(
      "--out", out_dir_,
      "write plant.json, timeseries.csv and the latency trace (trace_*.csv) here at exit");
  app.add_flag("--remote-escs", remote_escs_cli_,
               "with --can none: the ESC nodes run on a bus elsewhere (esc_nodes); apply the "
               "thrusts they decoded from the frames (pendant/sim/esc_node_thrusts)");
  app.add_flag(
      "--start-on-arm", start_on_arm_,
      "hold the initial state until armed (an arm command, or esc_output reporting armed)");
  // --fc px4: a simulated PX4 on uXRCE-DDS (px4_fc.hpp).
  app.add_option("--fc", fc_cli_,
                 "flight controller: stack (Pendant's sensor topics, DroneCAN ESCs) or px4 (PX4's "
                 "uXRCE-DDS topics, offboard ActuatorMotors)")
      ->check(CLI::IsMember({"stack", "px4"}))
      ->capture_default_str();
  app.add_option("--fc-dds", fc_dds_cli_,
                 "--fc px4: the DDS vendor of the simulated PX4's side (the agent is Fast DDS)")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}))
      ->capture_default_str();
  dds::add_px4_cli_options(app, px4_options_.topics);
  app.add_option("--px4-clock-offset-s", px4_options_.clock_offset_s,
                 "--fc px4: PX4's clock minus CLOCK_REALTIME, s");
  app.add_option("--px4-clock-drift-ppm", px4_options_.clock_drift_ppm,
                 "--fc px4: PX4's clock rate minus CLOCK_MONOTONIC's, ppm")
      ->check(CLI::Range(-10000.0, 10000.0));
  app.add_option("--px4-clock-step", px4_clock_step_cli_,
                 "--fc px4: t_s,step_s: PX4's clock jumps by step_s at run time t_s (repeatable, "
                 "or ';' between steps)")
      ->delimiter(';');
  app.add_option("--px4-offboard-timeout-s", px4_options_.offboard_timeout_s,
                 "--fc px4: offboard is lost this long after the last heartbeat (COM_OF_LOSS_T)")
      ->check(CLI::PositiveNumber);
}

void PlantSimNode::configure_node(const config::ConfigNode& root) {
  platform_ = service::resolve_platform(root, platform_cli_);
  model_.emplace(model::load_pendulum_params(root.child("model")));
  geometry_ = allocation::make_geometry(platform_);
  const auto& svc = service_config();
  if (seed_ == 1 && svc.has("seed")) seed_ = svc.require<std::uint64_t>("seed");
  const sensors::SensorParams sensor_params = sensors::load_sensor_params(root.child("sensors"));
  sensors_.emplace(*model_, sensor_params, seed_);
  // The sensors can only publish on ticks: above 1 kHz the tick shrinks to 1 ms / n so every
  // sample of a 2 kHz orientation stream gets its own tick (the record stays at 500 Hz).
  const double fastest_hz =
      std::max({1000.0, sensor_params.orientation_rate_hz, sensor_params.angular_rate_rate_hz});
  const auto n = static_cast<std::uint64_t>(std::ceil(fastest_hz / 1000.0 - 1e-9));
  tick_ns_ = 1'000'000 / n;
  tick_s_ = static_cast<double>(tick_ns_) * 1e-9;
  record_every_ = 2 * n;

  const auto plant = root.child("plant_sim");
  plant.check_keys({"initial_q", "max_duration_s"});
  const std::vector<double> q0 =
      initial_cli_.empty()
          ? plant.get_vector("initial_q", {std::begin(kPaperInitialQ), std::end(kPaperInitialQ)}, 5)
          : config::parse_number_list(initial_cli_, "--initial", 5);
  for (int i = 0; i < 5; ++i) x_(i) = q0[static_cast<std::size_t>(i)];
  const double max_duration = plant.get_positive("max_duration_s", 600.0);
  for (const auto& d : disturbance_cli_) {
    const auto v = config::parse_number_list(d, "--disturbance", 8);
    Disturbance dist;
    dist.start_s = v[0];
    dist.duration_s = v[1];
    for (int i = 0; i < 6; ++i) dist.wrench_b(i) = v[static_cast<std::size_t>(2 + i)];
    disturbances_.push_back(dist);
  }
  disturbances_.reserve(disturbances_.size() + 64);  // topic requests append without allocating

  const auto esc = root.child("esc_sim");
  esc.check_keys({"first_node_id", "time_constant_s", "watchdog_timeout_s", "status_rate_hz"});
  const int first_node = esc.get<int>("first_node_id", 20);
  for (int i = 0; i < model::rotor_count(platform_); ++i) {
    esc_sim::EscConfig c;
    c.node_id = static_cast<std::uint8_t>(first_node + i);
    c.esc_index = static_cast<std::uint8_t>(i);
    c.motor.max_thrust_n = geometry_->max_thrust_n;
    c.motor.time_constant_s = esc.get_positive("time_constant_s", c.motor.time_constant_s);
    c.watchdog_timeout_s = esc.get_positive("watchdog_timeout_s", c.watchdog_timeout_s);
    c.status_rate_hz = esc.get_positive("status_rate_hz", c.status_rate_hz);
    escs_.push_back(std::make_unique<esc_sim::EscNode>(c));  // validates, throws
  }

  const bool px4 = fc_cli_ == "px4";
  const std::string iface = px4                ? "none"
                            : can_cli_.empty() ? svc.get<std::string>("can_interface", "vcan0")
                                               : can_cli_;
  if (iface != "none") {
    socketcan::Options can_options;
    can_options.receive_buffer_bytes = 1 << 20;
    can_.emplace(socketcan::SocketCan::open(iface, can_options));
  }
  if (remote_escs_cli_) {
    if (can_) {
      throw config::ConfigError("--remote-escs: --can '" + iface +
                                "': the ESC nodes are either here on the bus or remote; use --can "
                                "none with --remote-escs");
    }
    // Silent reports for longer than the nodes' own command watchdog: the rotors spin down.
    remote_escs_.emplace(escs_.size(), esc.get_positive("watchdog_timeout_s", 0.1));
    remote_reader_ = participant().create_reader<msg::EscNodeThrusts>("stream");
  }

  const double samples_per_s = sensor_params.orientation_rate_hz + sensor_params.velocity_rate_hz;
  if (px4) {
    for (const auto& step : px4_clock_step_cli_) {
      const auto v = config::parse_number_list(step, "--px4-clock-step", 2);
      px4_options_.clock_steps.emplace_back(v[0], v[1]);
    }
    px4_options_.vendor = dds::parse_vendor(fc_dds_cli_);
    px4_.emplace(options().dds, px4_options_, model::rotor_count(platform_),
                 geometry_->max_thrust_n,
                 esc.get_positive("time_constant_s", motor::MotorParams{}.time_constant_s),
                 static_cast<std::size_t>((max_duration + 60.0) * samples_per_s) + 16);
  } else {
    attitude_ = participant().create_writer<msg::Attitude>("sensor");
    velocity_ = participant().create_writer<msg::Velocity>("sensor");
  }
  arm_ = participant().create_reader<msg::ArmCommand>("state");
  disturbance_ = participant().create_reader<msg::DisturbanceCommand>("event");
  active_ = participant().create_reader<msg::ActiveController>("state");
  thrust_report_ = participant().create_reader<msg::MotorThrusts>("stream");

  const auto rows = static_cast<std::size_t>(max_duration * 500.0) + 16;
  rows_.reserve(rows);
  // The trace also covers the time before the start (sensors publish while held): one minute more.
  const auto trace_rows = static_cast<std::size_t>((max_duration + 60.0) * samples_per_s) + 16;
  trace_attitude_.reserve(trace_rows);
  trace_thrusts_.reserve(trace_rows + static_cast<std::size_t>((max_duration + 60.0) * 200.0));
  trace_can_.reserve(trace_thrusts_.capacity());
  swaps_.reserve(64);
  started_ = !start_on_arm_;

  auto& h = health();
  h.add_counter("overruns", &overruns_);
  h.add_counter("attitude_pub", &attitude_published_);
  h.add_counter("velocity_pub", &velocity_published_);
  h.add_counter("commands_rx", &commands_rx_);
  h.add_counter("frames_rx", &frames_rx_);
  h.add_counter("malformed_rx", &malformed_rx_);
  h.add_counter("status_tx", &status_tx_);
  h.add_counter("tx_dropped", &tx_dropped_);
  h.add_counter("esc_watchdog", &esc_watchdog_trips_);
  h.add_counter("non_finite_state", &non_finite_state_);
  if (remote_escs_) {
    h.add_counter("remote_reports", &remote_reports_);
    h.add_counter("remote_silences", &remote_silences_);
    h.add_counter("remote_long_gaps", &remote_long_gaps_);
    h.add_counter("remote_max_gap_us", &remote_max_gap_us_);
  }
}

void PlantSimNode::spin_once(dds::WaitSet& /*waitset*/) {
  std::uint64_t now = rt::monotonic_ns();
  if (next_tick_ns_ == 0) next_tick_ns_ = now;
  if (now < next_tick_ns_) {
    rt::sleep_until_ns(next_tick_ns_);
    now = rt::monotonic_ns();
  } else if (now - next_tick_ns_ > kOverrunNs) {
    ++overruns_;
    next_tick_ns_ = now;
  }
  tick(next_tick_ns_);
  next_tick_ns_ += tick_ns_;
  health().tick(now);
}

void PlantSimNode::send(const dronecan::CanFrame& frame) noexcept {
  if (can_->send(frame) == socketcan::SendResult::kSent) {
    ++status_tx_;
  } else {
    ++tx_dropped_;
  }
}

void PlantSimNode::tick(std::uint64_t now_ns) noexcept {
  read_topics(now_ns);
  read_bus(now_ns);
  allocation::ThrustVector thrust(static_cast<Eigen::Index>(escs_.size()));
  std::uint64_t trips = 0;
  if (px4_) px4_->step(now_ns, tick_s_);
  for (std::size_t i = 0; i < escs_.size(); ++i) {
    if (px4_) {
      thrust(static_cast<Eigen::Index>(i)) = px4_->thrust_n(i);  // --fc px4: ActuatorMotors
    } else if (can_) {
      escs_[i]->poll(now_ns, *this);
      thrust(static_cast<Eigen::Index>(i)) = escs_[i]->thrust_n();
      trips += escs_[i]->watchdog_trips();
    } else if (remote_escs_) {
      thrust(static_cast<Eigen::Index>(i)) = remote_escs_->thrust_n(i, now_ns);
    } else {
      thrust(static_cast<Eigen::Index>(i)) = reported_thrust_n_[i];  // --can none
    }
  }
  if (remote_escs_) {  // the remote nodes' bus counters, as plant_sim's own nodes would count them
    trips = remote_escs_->watchdog_trips();
    commands_rx_ = remote_escs_->commands();
    status_tx_ = remote_escs_->status_sent();
    malformed_rx_ = remote_escs_->malformed_rx();
    remote_reports_ = remote_escs_->reports();
    remote_silences_ = remote_escs_->silences();
    remote_long_gaps_ = remote_escs_->long_gaps();
    remote_max_gap_us_ = remote_escs_->max_gap_ns() / 1000;
  }
  esc_watchdog_trips_ = trips;
  applied_wrench_ = geometry_->body * thrust + disturbance_at(t_s_);
  if (started_) {
    const model::Vector10d next = model_->rk4_step(x_, applied_wrench_, tick_s_);
    if (next.allFinite()) {
      x_ = next;
    } else {
      ++non_finite_state_;  // keep the last finite state; reported, never published as NaN
    }
    ++ticks_since_start_;
    t_s_ = static_cast<double>(ticks_since_start_) * tick_s_;
    if (ticks_since_start_ % record_every_ == 0) {  // 500 Hz record, the controller's rate
      metrics_.add(t_s_, 0.002, x_.head<5>(), thrust, geometry_->max_thrust_n, last_reachable_);
      if (rows_.size() < rows_.capacity()) {
        Row r{t_s_, x_, {}, applied_wrench_};
        for (Eigen::Index i = 0; i < thrust.size(); ++i)
          r.thrust_n[static_cast<std::size_t>(i)] = thrust(i);
        rows_.push_back(r);
      }
    }
  }
  ++ticks_total_;
  publish_sensors(now_ns);
}

model::Vector6d PlantSimNode::disturbance_at(double t_s) const noexcept {
  model::Vector6d w = model::Vector6d::Zero();
  for (const auto& d : disturbances_) {
    if (t_s >= d.start_s && t_s < d.start_s + d.duration_s) w += d.wrench_b;
  }
  return w;
}

void PlantSimNode::read_topics(std::uint64_t /*now_ns*/) noexcept {
  msg::ArmCommand a;
  while (arm_.take(a)) {
    if (a.request_id == last_arm_request_) continue;
    last_arm_request_ = a.request_id;
    if (a.arm && !started_) started_ = true;  // time 0 of the run
  }
  msg::DisturbanceCommand d;
  while (disturbance_.take(d)) {
    if (d.request_id == last_disturbance_request_ ||
        disturbances_.size() == disturbances_.capacity())
      continue;
    last_disturbance_request_ = d.request_id;
    Disturbance dist;
    dist.start_s = t_s_;
    dist.duration_s = static_cast<double>(d.duration_ns) * 1e-9;
    for (int i = 0; i < 6; ++i) dist.wrench_b(i) = d.wrench_b[static_cast<std::size_t>(i)];
    if (dist.wrench_b.allFinite()) disturbances_.push_back(dist);
  }
  msg::ActiveController c;
  while (active_.take(c)) {
    const std::string_view name = text_of(c.controller_name);
    if (initial_controller_.empty()) initial_controller_ = name;
    if (!active_controller_.empty() && name != active_controller_ &&
        swaps_.size() < swaps_.capacity()) {
      swaps_.push_back(Swap{t_s_, active_controller_, std::string(name)});
    }
    active_controller_ = name;
  }
  if (remote_escs_) {
    msg::EscNodeThrusts r;
    while (remote_reader_.take(r)) remote_escs_->on_report(r, rt::monotonic_ns());
  }
  msg::MotorThrusts m;
  while (thrust_report_.take(m)) {
    // esc_output saying "armed" starts the run too: the operator's arm command is written once and
    // may be gone before this reader matched its writer.
    if (m.arm_state == msg::ArmState::ARM_ARMED && !started_) started_ = true;
    last_reachable_ = m.reachable;
    for (std::size_t i = 0; i < reported_thrust_n_.size(); ++i) {
      const double f = i < m.count ? m.thrust[i] : 0.0;
      reported_thrust_n_[i] = std::isfinite(f) ? f : 0.0;
    }
    const auto& h = m.header;
    record(trace_thrusts_,
           ThrustRecord{TraceRecord{h.seq, h.source_seq, h.source_timestamp_sample, h.timestamp},
                        static_cast<std::uint32_t>(m.zero_reason),
                        std::min<std::uint32_t>(h.upstream_count, 4), h.upstream_published});
  }
}

void PlantSimNode::read_bus(std::uint64_t now_ns) noexcept {
  if (!can_) return;
  observer_.expire(now_ns);  // a transfer whose last frame never came: timed out, counted
  // Every malformed input, unfinished transfers (interrupted, timed out) included.
  malformed_rx_ = observer_.counters().malformed();
  socketcan::RxFrame rx;
  while (can_->receive(rx, 0)) {
    ++frames_rx_;
    for (auto& esc : escs_) esc->on_frame(rx.frame, now_ns);
    const std::uint64_t rx_mono = rx.timestamp_ns != 0 ? rx.timestamp_ns : now_ns;  // MONOTONIC
    dronecan::Transfer t;
    // Fed with the kernel receive time, so t.timestamp_ns is the first frame's receive time.
    const auto r = observer_.feed(rx.frame, rx_mono, t);
    malformed_rx_ = observer_.counters().malformed();
    if (r.outcome != dronecan::FeedResult::kComplete ||
        t.kind != dronecan::MessageKind::kRawCommand)
      continue;
    ++commands_rx_;
    // Keepalive and disarmed zero commands continue the transfer ids without a sample behind
    // them: flagged, so the latency join skips all-zero ones (launch/pendant_launch/analysis.py).
    bool any = false;
    for (std::size_t i = 0; i < t.raw_command.count; ++i) any = any || t.raw_command.cmd[i] != 0;
    record(trace_can_, CanRecord{t.timestamp_ns, rx_mono, t.transfer_id, any});
  }
}

void PlantSimNode::publish_sensors(std::uint64_t now_ns) noexcept {
  // The sensors run from the first tick, also while the state is held before the start, so the
  // estimator has converged on the initial state when the run begins.
  const double t_sensor = static_cast<double>(ticks_total_) * tick_s_;
  const sensors::SensorOutput out = sensors_->sample(t_sensor, x_);
  if (px4_) {
    publish_px4(now_ns, out);
    return;
  }
  if (out.orientation) {
    msg::Attitude a{};
    a.header = service::source_header(now_ns, attitude_seq_++);
    const Eigen::Quaterniond q = ingest::attitude_model_to_fc(out.orientation->q_world_body);
    a.quaternion_ned_frd = {q.w(), q.x(), q.y(), q.z()};
    const model::Vector5d qd = x_.tail<5>();
    const Eigen::Vector3d w_b =
        model_->body_jacobian(model::Vector5d(x_.head<5>())).bottomRows<3>() * qd;
    const Eigen::Vector3d w_frd =
        ingest::flip_yz(out.angular_rate ? out.angular_rate->w_body_radps : w_b);
    a.angular_rate_frd = {w_frd.x(), w_frd.y(), w_frd.z()};
    a.header.timestamp = rt::monotonic_ns();  // the publish time, as the services stamp theirs
    if (attitude_.write(a)) {
      ++attitude_published_;
      record(trace_attitude_, TraceRecord{a.header.seq, a.header.seq, a.header.timestamp_sample,
                                          a.header.timestamp});
    }
  }
  if (out.velocity) {
    msg::Velocity v{};
    v.header = service::source_header(now_ns, velocity_seq_++);
    const Eigen::Vector3d v_ned = ingest::flip_yz(out.velocity->v_world_mps);
    v.velocity_ned = {v_ned.x(), v_ned.y(), v_ned.z()};
    if (velocity_.write(v)) ++velocity_published_;
  }
}

void PlantSimNode::publish_px4(std::uint64_t now_ns, const sensors::SensorOutput& out) noexcept {
  const model::Vector5d qd = x_.tail<5>();
  const Eigen::Vector3d w_b =
      model_->body_jacobian(model::Vector5d(x_.head<5>())).bottomRows<3>() * qd;
  const Eigen::Vector3d w_frd =
      ingest::flip_yz(out.angular_rate ? out.angular_rate->w_body_radps : w_b);
  if (out.orientation) {
    last_q_ned_frd_ = ingest::attitude_model_to_fc(out.orientation->q_world_body);
    px4_->publish_attitude(now_ns, t_s_, last_q_ned_frd_, w_frd);
    attitude_published_ = px4_->counters().attitude_published;
  }
  if (out.velocity) {
    px4_->publish_odometry(now_ns, t_s_, ingest::flip_yz(out.velocity->v_world_mps),
                           last_q_ned_frd_, w_frd);
    velocity_published_ = px4_->counters().odometry_published;
  }
}

void PlantSimNode::on_shutdown() {
  if (!out_dir_.empty()) {
    write_report();
    write_trace();
  }
}

void PlantSimNode::write_trace() const {
  namespace fs = std::filesystem;
  const fs::path dir(out_dir_);
  constexpr const char* kHeader = "seq,source_seq,source_ts_ns,published_ns";
  auto write_fields = [](std::ostream& f, const TraceRecord& r) {
    f << r.seq << ',' << r.source_seq << ',' << r.source_ts << ',' << r.published;
  };
  std::ofstream a(dir / "trace_attitude.csv");
  a << kHeader << "\n";
  for (const auto& r : trace_attitude_) {
    write_fields(a, r);
    a << '\n';
  }
  // upstream_i_ns: the report's in-band hop trace (idl/header.idl); for the stack's chain
  // 0 attitude, 1 measurement, 2 estimate, 3 wrench command publish time.
  std::ofstream t(dir / "trace_thrusts.csv");
  t << kHeader << ",zero_reason,upstream_count,upstream_0_ns,upstream_1_ns,upstream_2_ns,"
    << "upstream_3_ns\n";
  for (const auto& r : trace_thrusts_) {
    write_fields(t, r.header);
    t << ',' << r.zero_reason << ',' << r.upstream_count;
    for (const std::uint64_t u : r.upstream) t << ',' << u;
    t << '\n';
  }
  std::ofstream c(dir / "trace_can.csv");
  c << "transfer_id,first_rx_ns,last_rx_ns,nonzero\n";
  for (const auto& r : trace_can_) {
    c << static_cast<unsigned>(r.transfer_id) << ',' << r.first_rx_ns << ',' << r.last_rx_ns << ','
      << (r.nonzero ? 1 : 0) << '\n';
  }
  const nlohmann::json info = {{"tick_ns", tick_ns_},
                               {"can", can_.has_value()},
                               {"full", trace_attitude_.size() == trace_attitude_.capacity() ||
                                            trace_thrusts_.size() == trace_thrusts_.capacity() ||
                                            trace_can_.size() == trace_can_.capacity()}};
  std::ofstream(dir / "trace_info.json") << info.dump(2) << "\n";
}

void PlantSimNode::write_report() const {
  namespace fs = std::filesystem;
  const fs::path dir(out_dir_);
  fs::create_directories(dir);
  const auto s = metrics_.summary();
  nlohmann::json j;
  j["platform"] = std::string(model::to_string(platform_));
  j["controller"] = initial_controller_;
  j["dt_control_s"] = 0.002;
  j["dt_physics_s"] = tick_s_;
  j["duration_s"] = s.duration_s;
  j["settling_time_s"] =
      s.settling_time_s ? nlohmann::json(*s.settling_time_s) : nlohmann::json(nullptr);
  j["max_abs_q_rad"] = to_json(s.max_abs_q_rad);
  j["iae_q"] = to_json(s.iae_q);
  j["energy_hat"] = s.energy_hat;
  j["energy_hat_motor_model"] =
      "pwm_i = normalised throttle = sqrt(F_i / F_max), F_max = 9 N (core/motor)";
  j["saturated_fraction"] = s.unreachable_fraction;
  j["rotor_saturation_fraction"] = s.rotor_saturation_fraction;
  j["peak_thrust_n"] = s.peak_thrust_n;
  j["final_q_rad"] = std::vector<double>(x_.data(), x_.data() + 5);
  nlohmann::json swaps = nlohmann::json::array();
  for (const auto& w : swaps_) swaps.push_back({{"t_s", w.t_s}, {"from", w.from}, {"to", w.to}});
  j["controller_swaps"] = swaps;
  j["seed"] = seed_;
  if (px4_) j["px4"] = px4_->report();
  j["plant_counters"] = {{"overruns", overruns_},
                         {"attitude_published", attitude_published_},
                         {"velocity_published", velocity_published_},
                         {"commands_rx", commands_rx_},
                         {"malformed_rx", malformed_rx_},
                         {"esc_watchdog_trips", esc_watchdog_trips_},
                         {"non_finite_state", non_finite_state_}};
  std::ofstream(dir / "plant.json") << j.dump(2) << "\n";

  std::ofstream ts(dir / "timeseries.csv");
  ts << "t_s,q1,q2,q3,q4,q5,qd1,qd2,qd3,qd4,qd5";
  for (int i = 0; i < model::rotor_count(platform_); ++i) ts << ",thrust" << i + 1 << "_n";
  ts << ",fx,fy,fz,mx,my,mz\n";
  for (const auto& r : rows_) {
    ts << r.t_s;
    for (int i = 0; i < 10; ++i) ts << ',' << r.x(i);
    for (int i = 0; i < model::rotor_count(platform_); ++i)
      ts << ',' << r.thrust_n[static_cast<std::size_t>(i)];
    for (int i = 0; i < 6; ++i) ts << ',' << r.wrench_b(i);
    ts << '\n';
  }
}

}  // namespace pendant::plant_sim
