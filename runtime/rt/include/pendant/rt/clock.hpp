// The one clock module of the stack. Every message time field (timestamp, timestamp_sample) is
// CLOCK_MONOTONIC in nanoseconds; on one host no synchronisation is needed. CLOCK_REALTIME appears
// only where the kernel or a tool stamps with it (SocketCAN receive times, candump -L): convert it
// here, once (runtime/socketcan does for received frames), never with a private copy.
// Header-only, no dependencies: target pendant::clock.
#pragma once

#include <cstdint>
#include <ctime>

namespace pendant::rt {

/// Nanoseconds of `clock` (CLOCK_MONOTONIC, CLOCK_REALTIME, ...). Async-signal-safe, no allocation.
inline std::uint64_t clock_ns(clockid_t clock) noexcept {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ull +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

/// Nanoseconds of CLOCK_MONOTONIC: the stack's time base.
inline std::uint64_t monotonic_ns() noexcept {
  return clock_ns(CLOCK_MONOTONIC);
}

/// Nanoseconds of CLOCK_REALTIME (wall clock; steps with NTP): only to meet kernel/tool stamps.
inline std::uint64_t realtime_ns() noexcept {
  return clock_ns(CLOCK_REALTIME);
}

/// CLOCK_REALTIME - CLOCK_MONOTONIC now, and how well it is known.
struct ClockOffset {
  std::int64_t offset_ns = 0;        ///< realtime - monotonic, ns
  std::uint64_t uncertainty_ns = 0;  ///< half the monotonic bracket around the realtime read
};

/// Measures CLOCK_REALTIME - CLOCK_MONOTONIC from the tightest of `tries` monotonic brackets
/// around a realtime read (error <= the returned uncertainty). No allocation.
inline ClockOffset realtime_minus_monotonic(int tries = 1) noexcept {
  ClockOffset best{0, UINT64_MAX};
  for (int i = 0; i < (tries < 1 ? 1 : tries); ++i) {
    const std::uint64_t m0 = monotonic_ns();
    const std::uint64_t r = realtime_ns();
    const std::uint64_t m1 = monotonic_ns();
    const std::uint64_t half = (m1 - m0) / 2;
    if (half < best.uncertainty_ns) {
      best.uncertainty_ns = half;
      best.offset_ns = static_cast<std::int64_t>(r) - static_cast<std::int64_t>(m0 + half);
    }
  }
  return best;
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
