#include "pendant/ingest/px4_clock.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace pendant::ingest {

std::string validate(const Px4ClockParams& p) {
  if (p.jump_threshold_ns <= 0)
    return "jump_threshold_ms: " + std::to_string(static_cast<double>(p.jump_threshold_ns) * 1e-6) +
           ": must be > 0";
  if (p.jump_confirm < 1 || p.jump_confirm > 1000)
    return "jump_confirm: " + std::to_string(p.jump_confirm) + ": must be in 1..1000";
  if (p.jump_span_ns < 0)
    return "jump_span_ms: " + std::to_string(static_cast<double>(p.jump_span_ns) * 1e-6) +
           ": must be >= 0";
  if (!(p.rise_gain > 0.0 && p.rise_gain <= 1.0))
    return "rise_gain: " + std::to_string(p.rise_gain) + ": must be in (0, 1]";
  return {};
}

Px4ClockMapper::Px4ClockMapper(const Px4ClockParams& params) : params_(params) {
  if (const auto e = validate(params); !e.empty()) throw std::invalid_argument("px4 clock: " + e);
}

void Px4ClockMapper::reset() noexcept {
  initialized_ = false;
  offset_ns_ = 0;
  rise_carry_ns_ = 0.0;
  candidates_ = 0;
}

Px4ClockMapper::Status Px4ClockMapper::update(std::uint64_t px4_us,
                                              std::uint64_t local_rx_ns) noexcept {
  ++counters_.samples;
  // Both times fit int64 in ns: PX4 epoch microseconds (~1.8e15) x 1000 < 9.2e18.
  const std::int64_t m =
      static_cast<std::int64_t>(local_rx_ns) - static_cast<std::int64_t>(px4_us * 1000U);
  if (!initialized_) {
    initialized_ = true;
    offset_ns_ = m;
    rise_carry_ns_ = 0.0;
    candidates_ = 0;
    return Status::kFirst;
  }
  const std::int64_t r = m - offset_ns_;
  if (std::llabs(r) > params_.jump_threshold_ns) {
    // A candidate: consecutive ones must agree with each other (one new clock, not scattered
    // garbage) before the estimate restarts.
    if (candidates_ == 0 || std::llabs(m - candidate_first_) > params_.jump_threshold_ns) {
      candidates_ = 0;
      candidate_first_ = m;
      candidate_min_ = m;
      candidate_first_rx_ns_ = local_rx_ns;
    }
    ++candidates_;
    if (m < candidate_min_) candidate_min_ = m;
    const bool spread =
        local_rx_ns >= candidate_first_rx_ns_ + static_cast<std::uint64_t>(params_.jump_span_ns);
    if (candidates_ >= params_.jump_confirm && spread) {
      offset_ns_ = candidate_min_;
      rise_carry_ns_ = 0.0;
      candidates_ = 0;
      ++counters_.jumps;
      return Status::kJump;
    }
    ++counters_.outliers;
    return Status::kOutlier;
  }
  candidates_ = 0;
  if (r < 0) {
    offset_ns_ = m;  // less delay than ever: the lower envelope
    rise_carry_ns_ = 0.0;
  } else {
    rise_carry_ns_ += params_.rise_gain * static_cast<double>(r);
    const double whole = std::floor(rise_carry_ns_);
    offset_ns_ += static_cast<std::int64_t>(whole);
    rise_carry_ns_ -= whole;
  }
  return Status::kTracked;
}

std::uint64_t Px4ClockMapper::to_local_ns(std::uint64_t px4_us) const noexcept {
  if (!initialized_) return 0;
  const std::int64_t t = static_cast<std::int64_t>(px4_us * 1000U) + offset_ns_;
  return t < 0 ? 0 : static_cast<std::uint64_t>(t);
}

std::uint64_t Px4ClockMapper::to_px4_us(std::uint64_t local_ns) const noexcept {
  const std::int64_t t = static_cast<std::int64_t>(local_ns) - offset_ns_;
  return t < 0 ? 0 : static_cast<std::uint64_t>(t) / 1000U;
}

}  // namespace pendant::ingest
