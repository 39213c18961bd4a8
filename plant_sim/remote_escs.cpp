#include "remote_escs.hpp"

#include <algorithm>
#include <cmath>

namespace pendant::plant_sim {

namespace {
double lag(double from_n, double target_n, double dt_s, double tau_s) noexcept {
  return target_n + (from_n - target_n) * std::exp(-dt_s / tau_s);
}
}  // namespace

RemoteEscModel::RemoteEscModel(std::size_t rotors, double silence_s) noexcept
    : rotors_(std::min<std::size_t>(rotors, allocation::kMaxRotors)),
      silence_ns_(static_cast<std::uint64_t>(silence_s * 1e9)) {}

void RemoteEscModel::on_report(const msg::EscNodeThrusts& r, std::uint64_t now_ns) noexcept {
  const std::size_t n = std::min<std::size_t>({r.count, rotors_, r.thrust.size()});
  bool finite = std::isfinite(r.time_constant_s) && r.time_constant_s > 0.0;
  for (std::size_t i = 0; i < n; ++i)
    finite = finite && std::isfinite(r.thrust[i]) && std::isfinite(r.target[i]);
  if (!finite) {
    ++rejected_;
    return;
  }
  if (have_report_ && now_ns > last_report_ns_) {
    const std::uint64_t gap = now_ns - last_report_ns_;
    max_gap_ns_ = std::max(max_gap_ns_, gap);
    if (gap > kLongGapNs) ++long_gaps_;
  }
  tau_s_ = r.time_constant_s;
  for (std::size_t i = 0; i < rotors_; ++i) {
    rotor_[i] = i < n ? Rotor{r.thrust[i], r.target[i], now_ns} : Rotor{0.0, 0.0, now_ns};
  }
  have_report_ = true;
  silent_ = false;
  last_report_ns_ = now_ns;
  ++reports_;
  std::uint64_t commands = 0, trips = 0;
  for (std::size_t i = 0; i < n; ++i) {
    commands = std::max<std::uint64_t>(commands, r.commands[i]);
    trips += r.watchdog_trips[i];
  }
  commands_ = commands;
  watchdog_trips_ = trips;
  status_sent_ = r.status_sent;
  malformed_rx_ = r.malformed_rx;
}

double RemoteEscModel::thrust_n(std::size_t i, std::uint64_t now_ns) noexcept {
  if (i >= rotors_ || !have_report_) return 0.0;
  Rotor& r = rotor_[i];
  if (!silent_ && now_ns > last_report_ns_ + silence_ns_) {
    // The reports stopped: from the silence on, the rotors spin down like a tripped watchdog's.
    silent_ = true;
    ++silences_;
  }
  if (silent_ && r.target_n != 0.0) {
    const std::uint64_t at = std::max(r.t_ns, last_report_ns_ + silence_ns_);
    r.thrust_n = lag(r.thrust_n, r.target_n, static_cast<double>(at - r.t_ns) * 1e-9, tau_s_);
    r.target_n = 0.0;
    r.t_ns = at;
  }
  if (now_ns <= r.t_ns) return r.thrust_n;
  return lag(r.thrust_n, r.target_n, static_cast<double>(now_ns - r.t_ns) * 1e-9, tau_s_);
}

}  // namespace pendant::plant_sim
