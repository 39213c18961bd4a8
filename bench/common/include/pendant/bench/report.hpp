// What every C++ benchmark reports beside its figures: percentiles of the timed samples (the one
// definition of core/metrics) and the machine they were taken on.
#pragma once

#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "pendant/metrics/percentile.hpp"

namespace pendant::bench {

/// Median, p90, p99 and maximum of one benchmark's samples (same unit as the samples).
struct Stats {
  double median, p90, p99, max;
};

/// @pre !v.empty()
inline Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const auto at = [&](double p) { return metrics::percentile_sorted(v, p); };
  return {at(50), at(90), at(99), v.back()};
}

/// Microseconds from a to b.
inline double micros(std::chrono::steady_clock::time_point a,
                     std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

/// The CPU's model name from /proc/cpuinfo ("unknown" where there is none).
inline std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

/// The machine a benchmark ran on: kernel (sysname, release), architecture, CPU model and
/// hardware threads, for the "machine" entry of its JSON.
inline nlohmann::json machine() {
  utsname uts{};
  uname(&uts);
  return {{"sysname", uts.sysname},
          {"release", uts.release},
          {"machine", uts.machine},
          {"cpu", cpu_model()},
          {"hardware_threads", std::thread::hardware_concurrency()}};
}

}  // namespace pendant::bench
