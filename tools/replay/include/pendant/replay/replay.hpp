// pendant::replay: imu_ingest's logic, the estimator and the controller re-run offline on a
// recording's sensor samples, in their recorded order and times (pure: no DDS, no I/O).
//
// Two passes over one recording:
//  - per stage: each stage gets its own recorded inputs (ingest: the sensor samples; estimator: the
//    recorded measurements and motor thrusts each recorded estimate names; controller: the
//    recorded estimates and switch requests) and its outputs are compared with what the stage
//    published. With the build and config of the recording all three reproduce them bit for bit,
//    up to the remainders counted below (tools/replay/README.md).
//  - chained: ingest -> estimator -> controller on the recorded sensor samples alone (the recorded
//    motor thrusts stand in for the plant: the replay is open loop, like PX4's EKF2 replay), with
//    whatever config is given; its estimates and wrenches are compared with the recorded ones. This
//    is how an EKF noise, gating, LQR weight or PD+ gain change is judged on flight data.
//
// The ingest and estimator stages run the very code of their services (core/ingest's
// measurement_wire.hpp, core/estimation's EstimatorCore); the controller stage the switcher.
//
// Nondeterminism, and how it is removed: a service's `now` (imu_ingest's stale/future checks, the
// estimator's `healthy`, not compared) is its receive time, which the recording does not hold; the
// publish time of the sample it made stands in (microseconds later). Which motor thrusts sample the
// estimator held and which measurements it consumed depend on its wake-ups: each estimate names
// them (estimate.idl), and the replay feeds exactly those. What an estimate cannot name (a second
// velocity sample between two estimates, a sample the recorder lost) is counted.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pendant/config/config_node.hpp"
#include "pendant/msg/all.hpp"

namespace pendant::replay {

template <typename T>
struct Stamped {
  std::uint64_t log_time;  ///< recorder's receive time, ns CLOCK_MONOTONIC
  T msg;
};

/// What the replay reads from a recording (decoded), each in file (= receive) order.
struct RecordedRun {
  std::vector<Stamped<msg::Attitude>> attitude;
  std::vector<Stamped<msg::Velocity>> velocity;
  std::vector<Stamped<msg::Measurement>> measurement;
  std::vector<Stamped<msg::MotorThrusts>> thrusts;
  std::vector<Stamped<msg::JointStateEstimate>> estimate;
  std::vector<Stamped<msg::WrenchCommand>> wrench;  ///< channel 0 only (the primary controller)
  std::vector<Stamped<msg::ControllerSwitchRequest>> switch_requests;
  std::vector<Stamped<msg::ActiveController>> active;
};

struct Options {
  std::string platform;    ///< "" : the recorded commands' platform, else the config's
  std::string controller;  ///< initial law, "" : the one of the first recorded command
};

/// One stage's outputs against the recorded ones, matched by sensor sample (source_seq,
/// source_timestamp_sample).
struct StageComparison {
  std::uint64_t replayed = 0;  ///< outputs the replay produced
  std::uint64_t recorded = 0;  ///< outputs in the recording
  /// recorded outputs whose inputs the recording lacks, so no replay can make them (ingest: a
  /// measurement of a sensor sample the recorder had not yet received, when its sensor readers
  /// matched after imu_ingest's measurement writer); `at_start` of them precede the first recorded
  /// sample of their sensor (the recording began late), the rest are losses within the recording.
  std::uint64_t without_inputs = 0;
  std::uint64_t without_inputs_at_start = 0;
  std::uint64_t matched = 0;     ///< replayed outputs with a recorded one for the same sample
  std::uint64_t exact = 0;       ///< matched and equal in every compared field, bit for bit
  double max_abs_diff = 0.0;     ///< over the compared floating-point fields of matched outputs
  std::string first_difference;  ///< "seq N: field a != b", empty when all exact
};

/// Per matched sample of the chained pass (for JSON and plots).
struct ChainedPoint {
  double t_s;  ///< sample time since the first recorded estimate's
  std::array<double, 5> q_recorded, q_replayed;
  std::array<double, 6> wrench_recorded, wrench_replayed;
  bool has_wrench;
};

struct Result {
  StageComparison ingest, estimator, controller;     ///< per stage
  StageComparison chained_estimate, chained_wrench;  ///< chained
  /// Filter updates the per-stage estimator could not re-run: the difference between the updates
  /// the live filter and the replayed one reached between two recorded estimates (more velocity
  /// samples than an estimate names, a measurement or an estimate the recording lost). The
  /// estimates from the first such gap on may differ.
  std::uint64_t estimator_unnamed = 0;
  /// Compared estimates from the first unnamed update on: the most that may differ (the rest are
  /// exact with the build and config of the recording).
  std::uint64_t estimator_after_unnamed = 0;
  /// Named thrusts samples not in the recording (the previously held one stays held).
  std::uint64_t estimator_missing_input = 0;
  /// 1 when the recording lost the filter's start (it began after the estimator did, or matched
  /// the estimate topic before the measurement topic): the filter starts from the first recorded
  /// estimate of a recorded measurement (EstimatorCore::seed), which is not compared.
  std::uint64_t estimator_seeded = 0;
  /// The chained pass: 1 when its filter started from a recorded estimate (the first orientation
  /// step whose measurement its ingest made), and the schedule's steps before that (measurements
  /// whose sensor samples the recording lacks: it began after the live ingest's first samples).
  std::uint64_t chained_seeded = 0;
  std::uint64_t chained_skipped_at_start = 0;
  std::array<double, 5> max_abs_dq{}, rms_dq{};            ///< chained estimate - recorded, rad
  std::array<double, 6> max_abs_dwrench{}, rms_dwrench{};  ///< chained wrench - recorded, N, N m
  std::vector<ChainedPoint> points;
  std::string platform, controller_name;  ///< as replayed
};

/// Runs both passes with the stack config `root` (its model, ingest, estimator, control sections).
/// @throws config::ConfigError / std::invalid_argument on a bad config (naming file and field).
Result run(const RecordedRun& run, const config::ConfigNode& root, const Options& options);

}  // namespace pendant::replay
