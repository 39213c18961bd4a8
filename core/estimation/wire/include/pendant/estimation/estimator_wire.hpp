// EstimatorCore's inputs and outputs <-> the messages (idl/measurement.idl, estimate.idl,
// actuation.idl): the one mapping the estimator service and tools/replay share. Header only; a
// separate target so that pendant::estimation itself stays free of the generated messages.
#pragma once

#include <cstddef>
#include <type_traits>

#include "pendant/estimation/estimator_core.hpp"
#include "pendant/msg/all.hpp"

namespace pendant::estimation {

static_assert(std::is_same_v<decltype(msg::JointStateEstimate::velocity_timestamp_sample),
                             std::array<std::uint64_t, kNamedVelocities>>,
              "idl/estimate.idl names kNamedVelocities velocity samples");

inline MeasurementSample from_wire(const msg::Measurement& m) noexcept {
  MeasurementSample s;
  s.orientation_available = m.orientation_available;
  s.velocity_available = m.velocity_available;
  s.orientation_t_ns = m.orientation_timestamp_sample;
  s.velocity_t_ns = m.velocity_timestamp_sample;
  s.q_wb = Eigen::Quaterniond(m.quaternion_wb[0], m.quaternion_wb[1], m.quaternion_wb[2],
                              m.quaternion_wb[3]);
  s.v_w = {m.velocity_w[0], m.velocity_w[1], m.velocity_w[2]};
  return s;
}

/// The wrench the rotors produce (esc_output's achieved wrench), N and N m in the body frame.
inline Vector6d achieved_wrench(const msg::MotorThrusts& t) noexcept {
  Vector6d u;
  for (int i = 0; i < 6; ++i) u(i) = t.achieved_wrench_b[static_cast<std::size_t>(i)];
  return u;
}

/// Fills every field of `out` but the header.
inline void to_wire(const EstimateOutput& e, msg::JointStateEstimate* out) noexcept {
  for (int i = 0; i < 5; ++i) {
    out->q[static_cast<std::size_t>(i)] = e.x(i);
    out->qdot[static_cast<std::size_t>(i)] = e.x(5 + i);
  }
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 10; ++c) out->covariance[static_cast<std::size_t>(r * 10 + c)] = e.p(r, c);
  }
  out->healthy = e.healthy;
  out->diverged = e.diverged;
  out->missed_updates = e.missed_updates;
  out->nis = e.nis;
  out->input_timestamp = e.input_ns;
  out->velocity_count = e.velocity_count;
  out->velocity_timestamp_sample = e.velocity_t_ns;
  out->velocity_input_timestamp = e.velocity_input_ns;
  out->updates = e.updates;
}

inline EstimateOutput from_wire(const msg::JointStateEstimate& in) noexcept {
  EstimateOutput e;
  for (int i = 0; i < 5; ++i) {
    e.x(i) = in.q[static_cast<std::size_t>(i)];
    e.x(5 + i) = in.qdot[static_cast<std::size_t>(i)];
  }
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 10; ++c) e.p(r, c) = in.covariance[static_cast<std::size_t>(r * 10 + c)];
  }
  e.healthy = in.healthy;
  e.diverged = in.diverged;
  e.missed_updates = in.missed_updates;
  e.nis = in.nis;
  e.input_ns = in.input_timestamp;
  e.velocity_count = in.velocity_count;
  e.velocity_t_ns = in.velocity_timestamp_sample;
  e.velocity_input_ns = in.velocity_input_timestamp;
  e.updates = in.updates;
  return e;
}

}  // namespace pendant::estimation
