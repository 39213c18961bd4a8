// Cost per allocate() call for the three platforms. Wrenches are drawn so that about half are
// reachable (thrusts inside the box mapped through A) and half saturate (large random wrenches),
// which is the mix the controller produces during a strong transient.
//
//   pendant-bench-allocation [--calls N] [--out FILE.json]
#include "pendant/allocation/allocator.hpp"
#include "pendant/bench/report.hpp"
#include "pendant/metrics/percentile.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace pa = pendant::allocation;
using pendant::model::PlatformKind;

namespace {

double percentile(const std::vector<double>& v, double q) {  // q in [0, 1]
  return pendant::metrics::percentile(v, q * 100.0);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Bounded thrust allocation: cost per call"};
  int calls = 20000;
  std::string out = "bench_allocation.json";
  app.add_option("--calls", calls, "calls per platform")->check(CLI::PositiveNumber);
  app.add_option("--out", out, "JSON output file");
  CLI11_PARSE(app, argc, argv);

  nlohmann::json report;
  report["machine"] = pendant::bench::machine();
  std::printf("machine: %s; %d calls per platform\n", report["machine"].dump().c_str(), calls);
  report["calls_per_platform"] = calls;
  std::printf("%-4s %10s %10s %10s %10s %12s %10s\n", "kind", "median_us", "p90_us", "p99_us",
              "max_us", "reachable_%", "mean_iter");
  for (auto kind : {PlatformKind::kOmnidirectional, PlatformKind::kPlanarThrust,
                    PlatformKind::kMinimalActuated}) {
    const auto geometry = pa::make_geometry(kind);
    const pa::Allocator alloc(geometry);
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<pa::WrenchVector> inputs;
    inputs.reserve(static_cast<std::size_t>(calls));
    for (int i = 0; i < calls; ++i) {
      if (i % 2 == 0) {
        pa::ThrustVector f(alloc.rotors());
        for (int j = 0; j < f.size(); ++j) f(j) = geometry.max_thrust_n * unit(rng);
        inputs.emplace_back(geometry.actuated * f);
      } else {
        pa::WrenchVector w(alloc.wrench_dimension());
        for (int j = 0; j < w.size(); ++j) w(j) = 20.0 * normal(rng);
        inputs.push_back(w);
      }
    }
    std::vector<double> us;
    us.reserve(inputs.size());
    int reachable = 0;
    long iterations = 0;
    for (const auto& w : inputs) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = alloc.allocate(w);
      const auto t1 = std::chrono::steady_clock::now();
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      reachable += r.reachable ? 1 : 0;
      iterations += r.iterations;
    }
    const double med = percentile(us, 0.5), p90 = percentile(us, 0.9), p99 = percentile(us, 0.99);
    const double mx = *std::max_element(us.begin(), us.end());
    const double reach_pct = 100.0 * reachable / static_cast<double>(calls);
    const double mean_iter = static_cast<double>(iterations) / static_cast<double>(calls);
    const auto name = std::string(pendant::model::to_string(kind));
    std::printf("%-4s %10.3f %10.3f %10.3f %10.3f %12.1f %10.2f\n", name.c_str(), med, p90, p99, mx,
                reach_pct, mean_iter);
    report["platforms"][name] = {{"median_us", med},
                                 {"p90_us", p90},
                                 {"p99_us", p99},
                                 {"max_us", mx},
                                 {"reachable_percent", reach_pct},
                                 {"mean_iterations", mean_iter}};
  }
  std::ofstream(out) << report.dump(2) << "\n";
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
