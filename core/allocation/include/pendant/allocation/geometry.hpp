// Rotor geometry of the three platforms: the allocation matrices that map rotor thrusts F (N, each
// in [0, F_max]) to the wrench they produce on the platform.
//
// Frame: the platform body frame B of pendant/model/pendulum.hpp (origin at the centre of mass, z
// up towards the cables at q = 0). Wrench order [Fx Fy Fz Mx My Mz] (N, N m).
//
// Planar-thrust (pt, 6 rotors) and minimal-actuated (ma, 4 rotors): the paper's A_p (3x6) and A_m
// (3x4), section II, entry for entry (including the printed 0.86 instead of sqrt(3)/2). Their rows
// are u_p = [Fx, Fy, Mz]; every thrust lies in the base plane through the centre of mass, so the
// rotors produce no Fz, Mx, My and the full 6xN body matrix is A with zero rows 2, 3, 4 (u = B
// u_p).
//
// Omnidirectional (od, 8 rotors): the paper scales SAM's matrix but does not print it, so this is
// our own balanced design (documented in core/allocation/README.md):
//   rotor i = 0..7 sits on a horizontal ring of radius r = 0.4 m (the arm length) in the body xy
//   plane at azimuth a_i = i * 45 deg: p_i = r [cos a_i, sin a_i, 0].
//   Its thrust direction is d_i = cos(b) s_i t_i + sin(b) z_i e_z with tilt b = 45 deg, the tangent
//   t_i = [-sin a_i, cos a_i, 0], the tangential sense s_i = +1, -1, +1, -1, ... (alternating) and
//   the vertical sense z_i = +1, +1, -1, -1, +1, +1, -1, -1 (pairs).
//   Column i of A is [d_i; p_i x d_i].
// Properties (tested): rank 6; sum_i [d_i; p_i x d_i] = 0, i.e. the all-ones vector is a strictly
// positive null vector, so positive thrusts reach every 6D wrench direction; by the ring symmetry
// every rotor carries the same share (|d_i| = 1, |p_i x d_i| = r). A A^T = diag(2, 2, 4, .32, .32,
// .64) plus a coupling of +-0.4 between (Fx, Fy) and (Mx, My). The platform hangs from cables, so
// no hover thrust is needed: the zero wrench costs zero thrust (min ||F||^2 gives F = 0) and a
// holding wrench w costs the minimum-norm positive F with A F = w.
#pragma once

#include "pendant/model/platform.hpp"
#include "pendant/motor/motor_model.hpp"

#include <Eigen/Core>

namespace pendant::allocation {

inline constexpr int kMaxRotors = 8;
inline constexpr int kMaxWrench = 6;

/// Thrusts of up to 8 rotors, N.
using ThrustVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRotors, 1>;
/// Actuated wrench (m <= 6 entries): od [Fx Fy Fz Mx My Mz], pt/ma [Fx Fy Mz].
using WrenchVector = model::ActuatedWrench;
/// m x N map from thrusts to the actuated wrench.
using AllocationMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxWrench, kMaxRotors>;
/// 6 x N map from thrusts to the full body wrench [F; M].
using BodyAllocationMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxRotors>;

inline constexpr double kArmLengthM = 0.4;                    ///< paper, section V-A
inline constexpr double kOdTiltRad = 0.78539816339744830962;  ///< 45 deg, see the header comment

struct PlatformGeometry {
  model::PlatformKind kind;
  AllocationMatrix actuated;  ///< A (m x N): actuated wrench = A F
  BodyAllocationMatrix body;  ///< 6 x N: body wrench [F; M] = body * F (= B * A)
  double max_thrust_n = motor::kDefaultMaxThrustN;  ///< per-rotor bound F_max, N
};

/// The geometry of one platform kind with the per-rotor bound `max_thrust_n` (> 0).
/// @throws std::invalid_argument for a non-positive or non-finite max_thrust_n.
PlatformGeometry make_geometry(model::PlatformKind kind,
                               double max_thrust_n = motor::kDefaultMaxThrustN);

/// The omnidirectional ring design above for a given arm radius and tilt (exposed for tests).
BodyAllocationMatrix omnidirectional_matrix(double arm_m = kArmLengthM,
                                            double tilt_rad = kOdTiltRad);

}  // namespace pendant::allocation
