// The delay margin of a law measured on the nonlinear offline loop (issue 22): the largest
// transport delay at which the run from the configured initial condition still damps (every
// |q_i| < settle_threshold_rad from some time to the end of the run) within `slowdown` x its
// delay-free settling time.
#pragma once

#include "pendant/allocation/allocator.hpp"
#include "pendant/control/params.hpp"
#include "pendant/model/pendulum.hpp"
#include "pendant/offline/simulation.hpp"

#include <optional>
#include <string>
#include <vector>

namespace pendant::offline {

struct SweepOptions {
  double max_delay_s = 0.060;  ///< largest delay tried
  double step_s = 0.001;       ///< margin resolution
  double slowdown = 2.0;       ///< "damps within slowdown x the delay-free settling time"
  double extra_s = 5.0;        ///< each run lasts slowdown x T0 + extra_s (it must stay damped)
  double never_s = 40.0;       ///< delay-free run length; never settling within it = no margin
};

struct DelayMargin {
  std::optional<double> settling_s;          ///< delay-free; nullopt: never damps
  std::optional<double> margin_s;            ///< nullopt: never damps, even without delay
  bool margin_at_limit = false;              ///< still damping at max_delay_s (margin is a bound)
  std::optional<double> first_failure_s;     ///< the first grid delay that did not damp in time
  std::optional<double> settling_at_20ms_s;  ///< settling with a 20 ms delay (the staleness bound)
  int runs = 0;
};

/// The presets --delay-sweep measures for a law ("default" is an alias and left out).
std::vector<std::string> sweep_presets(const std::string& law);

/// ControlParams whose `law` entry for `platform` is the preset `name`.
/// @throws std::invalid_argument for an unknown law or preset.
control::ControlParams preset_params(const std::string& law, const std::string& name,
                                     model::PlatformKind platform);

/// Settling time of one run of `law` with `params` under `settings` (nullopt: never).
std::optional<double> settling_time(const model::PendulumModel& model,
                                    const allocation::PlatformGeometry& geometry,
                                    const std::string& law, const control::ControlParams& params,
                                    const SimulationSettings& settings);

/// Scans the delay upwards in steps of options.step_s (a coarse pass of 4 steps, then the last
/// interval at full resolution) until the first run that does not damp in time.
DelayMargin measure_delay_margin(const model::PendulumModel& model,
                                 const allocation::PlatformGeometry& geometry,
                                 const std::string& law, const control::ControlParams& params,
                                 const SimulationSettings& base, const SweepOptions& options);

}  // namespace pendant::offline
