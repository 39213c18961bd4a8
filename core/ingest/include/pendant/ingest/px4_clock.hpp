// Maps PX4's microsecond clock onto the stack's time base (CLOCK_MONOTONIC, ns).
//
// PX4 stamps its samples in microseconds on its own clock: with UXRCE_DDS_SYNCT=1 (the default)
// the uxrce_dds_client shifts them onto the agent's clock (system time, us since the epoch), else
// they are PX4's time since boot. Neither is the companion's CLOCK_MONOTONIC, and the system clock
// can be stepped or slewed by NTP, PX4 can reboot, and the time sync can re-converge. This
// estimator learns offset = local receive time - PX4 sample time from the samples themselves:
//
//   * Every received sample gives m = t_rx_local - t_px4 = offset + transport delay (delay >= 0).
//     The estimate follows the lower envelope of m: a sample with a smaller m (less delay) than the
//     estimate lowers it at once; a larger m raises it by rise_gain x the excess per sample (a slow
//     creep that follows a clock running faster than CLOCK_MONOTONIC, i.e. drift; at 500 Hz and
//     rise_gain 0.01 a drift of d ppm leaves the estimate d x 0.2 us behind, 100 us at 500 ppm).
//   * So mapped times are PX4's sample times plus the smallest transport delay seen: never earlier
//     than the sample really was taken on a link whose delay does not drop below its minimum; the
//     staleness check (sensor_validator.hpp) then sees at most the delay's jitter on top.
//   * A residual beyond jump_threshold (either sign) is a jump candidate: that sample is mapped
//   with
//     the old estimate (so the validator refuses it as stale, from the future or going backwards)
//     and counted as an outlier. jump_confirm consecutive candidates whose own m agree within the
//     threshold and that arrived over at least jump_span of local time are a clock jump: the
//     estimate restarts from the smallest of their m (counted). A single corrupt timestamp, or the
//     backlog a stall of this process delivers at once (late samples all received together), never
//     moves the mapping.
//
// Pure and allocation-free; one instance per PX4 clock (all topics of one flight controller).
#pragma once

#include <cstdint>
#include <string>

namespace pendant::ingest {

struct Px4ClockParams {
  std::int64_t jump_threshold_ns = 50'000'000;  ///< residual beyond +-this: a jump candidate
  int jump_confirm = 5;                         ///< consecutive candidates that make a jump
  std::int64_t jump_span_ns = 6'000'000;        ///< ... received over at least this long
  double rise_gain = 0.01;  ///< fraction of a positive residual taken per sample
};

/// Returns "" when valid, else "field: value: reason".
std::string validate(const Px4ClockParams& p);

struct Px4ClockCounters {
  std::uint64_t samples = 0;
  std::uint64_t jumps = 0;     ///< confirmed clock jumps (the estimate restarted)
  std::uint64_t outliers = 0;  ///< samples beyond the jump threshold (mapped with the old estimate)
};

class Px4ClockMapper {
 public:
  enum class Status : std::uint8_t {
    kFirst,    ///< first sample: the estimate starts from it
    kTracked,  ///< within the threshold: estimate updated
    kOutlier,  ///< beyond the threshold, not (yet) a jump: old estimate kept
    kJump,     ///< this sample confirmed a jump: estimate restarted
  };

  /// @throws std::invalid_argument if validate(params) fails.
  explicit Px4ClockMapper(const Px4ClockParams& params = {});

  /// Feeds one sample: its PX4 time (us) and when it arrived here (ns CLOCK_MONOTONIC).
  Status update(std::uint64_t px4_us, std::uint64_t local_rx_ns) noexcept;
  /// A PX4 time on CLOCK_MONOTONIC, ns (0 before the first update; saturates at 0).
  std::uint64_t to_local_ns(std::uint64_t px4_us) const noexcept;
  /// A CLOCK_MONOTONIC time as PX4 time, us (the inverse of to_local_ns).
  std::uint64_t to_px4_us(std::uint64_t local_ns) const noexcept;

  bool initialized() const noexcept { return initialized_; }
  /// Current estimate of local - PX4, ns.
  std::int64_t offset_ns() const noexcept { return offset_ns_; }
  const Px4ClockCounters& counters() const noexcept { return counters_; }
  void reset() noexcept;

 private:
  Px4ClockParams params_;
  bool initialized_ = false;
  std::int64_t offset_ns_ = 0;
  double rise_carry_ns_ = 0.0;  ///< fractional part of the slow rise, ns
  int candidates_ = 0;
  std::int64_t candidate_min_ = 0;
  std::int64_t candidate_first_ = 0;
  std::uint64_t candidate_first_rx_ns_ = 0;
  Px4ClockCounters counters_{};
};

}  // namespace pendant::ingest
