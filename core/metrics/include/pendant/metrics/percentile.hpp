// The one percentile definition of the project, in C++ (benchmarks, tests) and in Python (the
// launcher's latency analysis, launch/pendant_launch/analysis.py): linear interpolation between
// the closest ranks, numpy.percentile's default ("linear", Hyndman and Fan's definition 7). For n
// sorted values x_0 <= ... <= x_{n-1} and p in [0, 100]: rank r = p / 100 * (n - 1),
// percentile = x_floor(r) + (r - floor(r)) * (x_floor(r)+1 - x_floor(r)). So p50 of an even count
// is the mean of the two middle values, p0 the minimum and p100 the maximum.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

namespace pendant::metrics {

/// The p-th percentile (p in [0, 100], clamped) of ascending `sorted`; NaN when empty.
inline double percentile_sorted(std::span<const double> sorted, double p) noexcept {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (rank - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

/// The p-th percentile (p in [0, 100]) of `values` in any order (sorts a copy); NaN when empty.
inline double percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  return percentile_sorted(values, p);
}

}  // namespace pendant::metrics
