// Motor and ESC command model shared by allocation, esc_output, the simulated ESCs and E-hat.
//
// A DroneCAN ESC takes a RawCommand value in [-8191, 8191]; the platforms use unidirectional
// propellers, so only [0, 8191] is used (negative values are treated as 0). Static thrust of a
// fixed-pitch propeller grows with the square of rotor speed, and rotor speed is proportional to
// the throttle command, so
//     thrust_N = max_thrust_N * (command / 8191)^2,   0 <= thrust_N <= max_thrust_N (9 N here).
// The normalised throttle ("pwm" in the paper's E-hat) is command / 8191 = sqrt(thrust / max).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pendant::motor {

inline constexpr int kRawCommandMax = 8191;        ///< int14 full scale of esc.RawCommand
inline constexpr double kDefaultMaxThrustN = 9.0;  ///< per-rotor limit from the paper

struct MotorParams {
  double max_thrust_n = kDefaultMaxThrustN;  ///< thrust at full command, N
  double time_constant_s = 0.03;             ///< first-order rotor lag, s (ESC simulation)
};

/// Normalised throttle in [0, 1] needed for `thrust_n` (clamped to [0, max]). NaN maps to 0.
inline double throttle_from_thrust(double thrust_n,
                                   double max_thrust_n = kDefaultMaxThrustN) noexcept {
  if (!(thrust_n > 0.0)) return 0.0;  // also catches NaN
  if (thrust_n >= max_thrust_n) return 1.0;
  return std::sqrt(thrust_n / max_thrust_n);
}

/// Thrust in N produced at normalised throttle `throttle` (clamped to [0, 1]).
inline double thrust_from_throttle(double throttle,
                                   double max_thrust_n = kDefaultMaxThrustN) noexcept {
  const double t = std::clamp(std::isnan(throttle) ? 0.0 : throttle, 0.0, 1.0);
  return max_thrust_n * t * t;
}

/// RawCommand value (0..8191) for a thrust in N, rounded to the nearest step.
inline std::int16_t command_from_thrust(double thrust_n,
                                        double max_thrust_n = kDefaultMaxThrustN) noexcept {
  return static_cast<std::int16_t>(
      std::lround(throttle_from_thrust(thrust_n, max_thrust_n) * kRawCommandMax));
}

/// Thrust in N commanded by a RawCommand value; negative (reverse) commands give 0.
inline double thrust_from_command(int command, double max_thrust_n = kDefaultMaxThrustN) noexcept {
  const int c = std::clamp(command, 0, kRawCommandMax);
  return thrust_from_throttle(static_cast<double>(c) / kRawCommandMax, max_thrust_n);
}

}  // namespace pendant::motor
