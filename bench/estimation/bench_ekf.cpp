// EKF cost per 500 Hz control step. The measurement stream is recorded first (truth integrated with
// the model's RK4, seeded sensor simulator), so only the filter is timed.
//
//   pendant-bench-ekf [--steps N] [--out FILE.json]
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "pendant/bench/report.hpp"
#include "pendant/estimation/ekf.hpp"
#include "pendant/sensors/sensor_simulator.hpp"

namespace pe = pendant::estimation;
namespace ps = pendant::sensors;
namespace pm = pendant::model;

namespace {

constexpr double kTick = 0.002;

struct Tick {
  double t_s;
  pm::Vector6d u;
  std::vector<ps::OrientationSample> orientation;
  std::vector<ps::VelocitySample> velocity;
};

pm::Vector6d wrench(double t) {
  pm::Vector6d u;
  u << 1.5 * std::sin(2.0 * t), -std::cos(1.3 * t), 0.0, 0.05 * std::sin(5.0 * t), 0.0,
      0.1 * std::sin(0.7 * t);
  return u;
}

std::vector<Tick> record(const pm::PendulumModel& model, int steps) {
  ps::SensorSimulator sensors(model, ps::SensorParams{}, 1);
  pm::Vector10d x = pm::Vector10d::Zero();
  x.head<5>() << 0.15, 0.2, 0.2, 0.0, 0.0;  // paper, section V-A
  double t = 0.0;
  std::vector<Tick> ticks;
  ticks.reserve(static_cast<std::size_t>(steps));
  for (int k = 0; k < steps; ++k) {
    Tick tick{t + kTick, wrench(t), {}, {}};
    while (sensors.next_sample_time_s() <= tick.t_s) {
      const double ts = sensors.next_sample_time_s();
      x = model.rk4_step(x, tick.u, ts - t);
      t = ts;
      const ps::SensorOutput out = sensors.sample(ts, x);
      if (out.orientation) tick.orientation.push_back(*out.orientation);
      if (out.velocity) tick.velocity.push_back(*out.velocity);
    }
    x = model.rk4_step(x, tick.u, tick.t_s - t);
    t = tick.t_s;
    ticks.push_back(std::move(tick));
  }
  return ticks;
}

using pendant::bench::micros;
using pendant::bench::Stats;
using pendant::bench::stats;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"EKF cost per 500 Hz step"};
  int steps = 20000;
  std::string out = "bench_ekf.json";
  app.add_option("--steps", steps, "control steps (2 ms each)")->check(CLI::PositiveNumber);
  app.add_option("--out", out, "JSON output file");
  CLI11_PARSE(app, argc, argv);

  const pm::PendulumModel model(pm::PendulumParams{});
  const std::vector<Tick> ticks = record(model, steps);

  pe::Ekf ekf(model, pe::EkfParams{});
  pm::Vector10d x0 = pm::Vector10d::Zero();
  x0.head<5>() << 0.15, 0.2, 0.2, 0.0, 0.0;
  ekf.initialize(0.0, x0, pe::Matrix10d::Identity() * 0.01);
  std::vector<double> step_us, orientation_us, velocity_us;
  step_us.reserve(ticks.size());
  orientation_us.reserve(ticks.size());
  velocity_us.reserve(ticks.size() / 4);
  for (const Tick& tick : ticks) {
    const auto t0 = std::chrono::steady_clock::now();
    // Stamp order across the two sensors, as the loop must apply them.
    std::size_t io = 0, iv = 0;
    while (io < tick.orientation.size() || iv < tick.velocity.size()) {
      const bool take_o =
          iv >= tick.velocity.size() ||
          (io < tick.orientation.size() && tick.orientation[io].t_s <= tick.velocity[iv].t_s);
      const auto a = std::chrono::steady_clock::now();
      if (take_o) {
        ekf.update_orientation(tick.orientation[io].t_s, tick.orientation[io].q_world_body);
        orientation_us.push_back(micros(a, std::chrono::steady_clock::now()));
        ++io;
      } else {
        ekf.update_velocity(tick.velocity[iv].t_s, tick.velocity[iv].v_world_mps);
        velocity_us.push_back(micros(a, std::chrono::steady_clock::now()));
        ++iv;
      }
    }
    ekf.predict_to(tick.t_s, tick.u);
    step_us.push_back(micros(t0, std::chrono::steady_clock::now()));
    ekf.hold_input(tick.u);
  }
  // Pure prediction over one full 2 ms period (one RK4 sub-step of x and P plus df/dx).
  std::vector<double> predict_us;
  predict_us.reserve(ticks.size());
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    const double t = ekf.time_s() + kTick;
    const auto a = std::chrono::steady_clock::now();
    ekf.predict_to(t, ticks[k].u);
    predict_us.push_back(micros(a, std::chrono::steady_clock::now()));
    if (k % 200 == 199) ekf.initialize(t, x0, pe::Matrix10d::Identity() * 0.01);  // keep P moderate
  }

  nlohmann::json report;
  report["machine"] = pendant::bench::machine();
  report["steps"] = steps;
  report["counters"] = {
      {"orientation_updates", ekf.counters().orientation_updates},
      {"velocity_updates", ekf.counters().velocity_updates},
      {"gated", ekf.counters().gated_orientation + ekf.counters().gated_velocity}};
  std::printf("cpu: %s, %u hardware threads\n", pendant::bench::cpu_model().c_str(),
              std::thread::hardware_concurrency());
  std::printf("%-34s %10s %10s %10s %10s %8s\n", "part", "median_us", "p90_us", "p99_us", "max_us",
              "samples");
  const auto row = [&](const char* name, const std::vector<double>& v) {
    const Stats s = stats(v);
    std::printf("%-34s %10.2f %10.2f %10.2f %10.2f %8zu\n", name, s.median, s.p90, s.p99, s.max,
                v.size());
    report["parts"][name] = {{"median_us", s.median},
                             {"p90_us", s.p90},
                             {"p99_us", s.p99},
                             {"max_us", s.max},
                             {"samples", v.size()}};
  };
  row("step (updates + predict_to)", step_us);
  row("predict_to (2 ms)", predict_us);
  row("update_orientation", orientation_us);
  row("update_velocity", velocity_us);
  std::ofstream(out) << report.dump(2) << "\n";
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
