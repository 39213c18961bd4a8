// The one clock of the stack: CLOCK_MONOTONIC in nanoseconds. Every message time field
// (timestamp, timestamp_sample) uses it; on one host no synchronisation is needed.
#pragma once

#include <cstdint>
#include <ctime>

namespace pendant::rt {

/// Nanoseconds of CLOCK_MONOTONIC. Async-signal-safe, does not allocate.
inline std::uint64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ull +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

/// Seconds between two monotonic_ns() readings (b - a), may be negative.
inline double seconds_between(std::uint64_t a_ns, std::uint64_t b_ns) noexcept {
  return static_cast<double>(static_cast<std::int64_t>(b_ns - a_ns)) * 1e-9;
}

/// Sleeps until an absolute CLOCK_MONOTONIC time (for fixed-rate loops without drift).
inline void sleep_until_ns(std::uint64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000ull);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000ull);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

}  // namespace pendant::rt
