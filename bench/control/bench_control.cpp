// Cost of one Controller::step() (the 500 Hz hot path) and of the LQR design, per platform.
// The states are a recorded closed-loop trajectory (the paper's initial condition q = (0.15, 0.2,
// 0.2, 0, 0), RK4 at 1 ms, controller at 500 Hz), so only step() is timed.
//
//   pendant-bench-control [--steps N] [--out FILE.json]
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "pendant/bench/report.hpp"
#include "pendant/control/controller.hpp"

namespace pc = pendant::control;
namespace pm = pendant::model;

namespace {

using pendant::bench::micros;
using pendant::bench::Stats;
using pendant::bench::stats;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Controller step cost"};
  int steps = 20000;
  std::string out = "bench_control.json";
  app.add_option("--steps", steps, "control steps (2 ms of simulated time each)")
      ->check(CLI::PositiveNumber);
  app.add_option("--out", out, "JSON output file");
  CLI11_PARSE(app, argc, argv);

  const pm::PendulumModel model(pm::PendulumParams{});
  const pc::ControlParams params;
  nlohmann::json report;
  report["machine"] = pendant::bench::machine();
  report["steps"] = steps;
  std::printf("machine: %s\n", report["machine"].dump().c_str());
  std::printf("%-8s %-4s %12s %10s %10s %10s %10s\n", "ctrl", "plat", "design_ms", "median_us",
              "p90_us", "p99_us", "max_us");
  for (const auto platform : {pm::PlatformKind::kOmnidirectional, pm::PlatformKind::kPlanarThrust,
                              pm::PlatformKind::kMinimalActuated}) {
    for (const auto name : pc::controller_names()) {
      const auto d0 = std::chrono::steady_clock::now();
      auto controller = pc::make_controller(name, platform, model, params);
      const double design_ms = micros(d0, std::chrono::steady_clock::now()) / 1000.0;
      // Record the states first.
      std::vector<pm::Vector10d> states;
      states.reserve(static_cast<std::size_t>(steps));
      pm::Vector10d x = pm::Vector10d::Zero();
      x.head<5>() << 0.15, 0.2, 0.2, 0.0, 0.0;
      controller->reset(x, 0.0);
      for (int k = 0; k < steps; ++k) {
        states.push_back(x);
        const pm::Vector6d u = controller->step(x, 0.002 * k);
        x = model.rk4_step(model.rk4_step(x, u, 1e-3), u, 1e-3);
        if (k % 5000 == 4999)
          x.head<5>() << 0.15, 0.2, 0.2, 0.0, 0.0;  // keep the motion non-trivial
      }
      std::vector<double> us;
      us.reserve(states.size());
      pm::Vector6d sink = pm::Vector6d::Zero();
      for (std::size_t k = 0; k < states.size(); ++k) {
        const auto a = std::chrono::steady_clock::now();
        sink += controller->step(states[k], 0.002 * static_cast<double>(k));
        us.push_back(micros(a, std::chrono::steady_clock::now()));
      }
      const Stats s = stats(us);
      std::printf("%-8s %-4s %12.3f %10.3f %10.3f %10.3f %10.3f%s\n", std::string(name).c_str(),
                  std::string(pm::to_string(platform)).c_str(), design_ms, s.median, s.p90, s.p99,
                  s.max, sink.allFinite() ? "" : " (non-finite output!)");
      report["results"].push_back(
          {{"controller", name},
           {"platform", pm::to_string(platform)},
           {"design_ms", design_ms},
           {"step_us", {{"median", s.median}, {"p90", s.p90}, {"p99", s.p99}, {"max", s.max}}}});
    }
  }
  std::ofstream(out) << report.dump(2) << "\n";
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
