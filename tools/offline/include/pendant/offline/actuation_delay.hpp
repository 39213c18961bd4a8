// The actuation path of the offline loop between the allocator and the plant: a transport delay
// (sensing to actuation) on top of the controller's sample-and-hold, and an optional first-order
// rotor lag (the ESC model of core/motor, time constant tau).
//
// A command issued at t_k is applied from t_k + delay_s until the next command's application time
// (zero-order hold, shifted). The rotor thrust follows the applied command through
// dF/dt = (F_cmd - F) / tau (tau = 0: F = F_cmd). `advance(a, b)` walks [a, b] in pieces on which
// the applied command is constant and reports, per piece, the mean rotor thrust over it (exact for
// the first-order lag under a constant command), which the plant integrates as a held input.
//
// Offline-only (allocates its queue); no I/O.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace pendant::offline {

class ActuationDelay {
 public:
  /// @throws std::invalid_argument for a negative or non-finite delay or time constant.
  ActuationDelay(double delay_s, double rotor_time_constant_s, const Eigen::VectorXd& initial)
      : delay_s_(delay_s), tau_s_(rotor_time_constant_s), applied_(initial), rotor_(initial) {
    if (!(delay_s >= 0.0) || !std::isfinite(delay_s))
      throw std::invalid_argument("actuation delay: delay_s: " + std::to_string(delay_s) +
                                  ": must be finite and >= 0");
    if (!(rotor_time_constant_s >= 0.0) || !std::isfinite(rotor_time_constant_s))
      throw std::invalid_argument(
          "actuation delay: rotor_time_constant_s: " + std::to_string(rotor_time_constant_s) +
          ": must be finite and >= 0");
  }

  /// Queues a command issued at t_issue (non-decreasing over calls).
  void push(double t_issue, const Eigen::VectorXd& command) {
    queue_.emplace_back(t_issue + delay_s_, command);
  }

  /// The command applied at time t (the newest whose application time is <= t).
  const Eigen::VectorXd& applied_at(double t) {
    while (!queue_.empty() && queue_.front().first <= t + kTimeEps) {
      applied_ = std::move(queue_.front().second);
      queue_.pop_front();
    }
    return applied_;
  }

  /// Rotor thrust now (equal to the applied command without a lag).
  const Eigen::VectorXd& rotor_thrust() const noexcept { return tau_s_ > 0.0 ? rotor_ : applied_; }

  /// Calls piece(t0, t1, mean_thrust) for consecutive pieces covering [a, b] on which the applied
  /// command is constant; advances the rotor state to b.
  template <typename Piece>
  void advance(double a, double b, Piece&& piece) {
    double t0 = a;
    while (t0 < b - kTimeEps) {
      const Eigen::VectorXd& cmd = applied_at(t0);
      double t1 = b;
      if (!queue_.empty() && queue_.front().first < b - kTimeEps) t1 = queue_.front().first;
      const double h = t1 - t0;
      if (tau_s_ > 0.0) {
        // F(s) = cmd + (F0 - cmd) e^{-s/tau}: mean over [0, h] and value at h.
        const double decay = std::exp(-h / tau_s_);
        const Eigen::VectorXd gap = rotor_ - cmd;
        const Eigen::VectorXd mean = cmd + gap * (tau_s_ / h) * (1.0 - decay);
        piece(t0, t1, mean);
        rotor_ = cmd + gap * decay;
      } else {
        piece(t0, t1, cmd);
        rotor_ = cmd;
      }
      t0 = t1;
    }
  }

  double delay_s() const noexcept { return delay_s_; }

 private:
  static constexpr double kTimeEps = 1e-12;  ///< s; event times are sums of ms steps
  double delay_s_;
  double tau_s_;
  Eigen::VectorXd applied_;
  Eigen::VectorXd rotor_;
  std::deque<std::pair<double, Eigen::VectorXd>> queue_;
};

}  // namespace pendant::offline
