// The controller interface the offline simulator and the controller service call.
//
// A Controller is pure: (state estimate, time) -> body wrench. No I/O, no logging; step() is
// noexcept and does not allocate (every matrix it needs is sized at construction). Construction may
// throw.
#pragma once

#include "pendant/control/params.hpp"
#include "pendant/model/pendulum.hpp"
#include "pendant/model/platform.hpp"

#include <memory>
#include <string_view>
#include <vector>

namespace pendant::control {

/// Pure controller: (state estimate, time) -> body wrench. step() is noexcept, does not allocate.
class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string_view name() const noexcept = 0;  // "lqr" | "pdplus"
  /// Makes the controller ready to take over at state x (bumpless transfer). LQR is stateless.
  /// PD+ keeps the configured setpoint by default (PdPlusParams::latch_setpoint_on_reset = false),
  /// or latches its task reference from x's task coordinates when that flag is set.
  virtual void reset(const model::Vector10d& x, double t_s) noexcept = 0;
  /// Full 6D body wrench [F; M] in the platform frame, N / N m; for pt/ma only the actuated axes
  /// (Fx, Fy, Mz) are non-zero (u = B u_p). Never non-finite: a non-finite input state gives a zero
  /// wrench.
  virtual model::Vector6d step(const model::Vector10d& x, double t_s) noexcept = 0;
};

/// "lqr" | "pdplus" for a platform. `model` must outlive the controller (PD+ evaluates it in every
/// step; LQR only while designing K). @throws std::invalid_argument naming the unknown controller
/// and the valid names, or when params are invalid or the LQR design fails.
std::unique_ptr<Controller> make_controller(std::string_view name, model::PlatformKind platform,
                                            const model::PendulumModel& model,
                                            const ControlParams& params);
std::vector<std::string_view> controller_names();

}  // namespace pendant::control
