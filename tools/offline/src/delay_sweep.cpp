#include "pendant/offline/delay_sweep.hpp"

#include "pendant/control/controller.hpp"

#include <cmath>
#include <stdexcept>

namespace pendant::offline {

std::vector<std::string> sweep_presets(const std::string& law) {
  std::vector<std::string> out;
  const auto names = law == "lqr" ? control::lqr_preset_names() : control::pdplus_preset_names();
  for (const auto n : names)
    if (n != "default") out.emplace_back(n);
  return out;
}

control::ControlParams preset_params(const std::string& law, const std::string& name,
                                     model::PlatformKind platform) {
  control::ControlParams p;
  const auto k = static_cast<std::size_t>(platform);
  if (law == "lqr") {
    const auto found = control::lqr_preset(name, platform);
    if (!found) throw std::invalid_argument("--preset: " + name + ": unknown LQR preset");
    p.lqr = *found;
    p.lqr_by_platform[k] = *found;
  } else if (law == "pdplus") {
    const auto found = control::pdplus_preset(name, platform);
    if (!found) throw std::invalid_argument("--preset: " + name + ": unknown PD+ preset");
    p.pdplus = *found;
    p.pdplus_by_platform[k] = *found;
  } else {
    throw std::invalid_argument("preset_params: " + law + ": unknown law");
  }
  return p;
}

std::optional<double> settling_time(const model::PendulumModel& model,
                                    const allocation::PlatformGeometry& geometry,
                                    const std::string& law, const control::ControlParams& params,
                                    const SimulationSettings& settings) {
  auto controller = control::make_controller(law, geometry.kind, model, params);
  const SimulationResult r = simulate(model, geometry, *controller, settings);
  return r.settling_time_s;
}

DelayMargin measure_delay_margin(const model::PendulumModel& model,
                                 const allocation::PlatformGeometry& geometry,
                                 const std::string& law, const control::ControlParams& params,
                                 const SimulationSettings& base, const SweepOptions& o) {
  DelayMargin m;
  SimulationSettings s = base;
  s.delay_s = 0.0;
  s.duration_s = o.never_s;
  m.settling_s = settling_time(model, geometry, law, params, s);
  ++m.runs;
  if (!m.settling_s) return m;
  const double bound = o.slowdown * *m.settling_s;
  s.duration_s = bound + o.extra_s;
  auto damps = [&](double delay) {
    s.delay_s = delay;
    ++m.runs;
    const auto t = settling_time(model, geometry, law, params, s);
    return std::optional<double>(t && *t <= bound ? t : std::nullopt);
  };
  const long steps = std::lround(o.max_delay_s / o.step_s);
  long good = 0;  // every grid delay <= good * step damps
  long coarse = 4;
  long i = 0;
  while (i < steps) {
    const long next = std::min(steps, i + coarse);
    if (damps(static_cast<double>(next) * o.step_s)) {
      i = next;
      good = next;
      continue;
    }
    if (coarse == 1) {
      m.first_failure_s = static_cast<double>(next) * o.step_s;
      break;
    }
    coarse = 1;  // refine the last interval
  }
  m.margin_s = static_cast<double>(good) * o.step_s;
  m.margin_at_limit = good == steps;
  SimulationSettings at20 = base;
  at20.delay_s = 0.020;
  at20.duration_s = o.never_s;
  m.settling_at_20ms_s = settling_time(model, geometry, law, params, at20);
  ++m.runs;
  return m;
}

}  // namespace pendant::offline
