// The three actuation concepts of the paper and which body-wrench axes each can produce.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string_view>

namespace pendant::model {

enum class PlatformKind {
  kOmnidirectional,  ///< "od": 8 tilted rotors, full 6D body wrench
  kPlanarThrust,     ///< "pt": 6 rotors in the base plane, [Fx, Fy, Mz]
  kMinimalActuated,  ///< "ma": 4 rotors in the base plane, [Fx, Fy, Mz]
};

/// Actuated wrench, at most 6 entries. For od it is the body wrench [Fx Fy Fz Mx My Mz]; for pt and
/// ma it is u_p = [Fx, Fy, Mz] (paper, section II-C).
using ActuatedWrench = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
/// Underactuation matrix B (6 x m): body wrench u = B u_p.
using UnderactuationMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6>;

/// "od", "pt", "ma" -> kind; anything else -> nullopt.
std::optional<PlatformKind> parse_platform(std::string_view name) noexcept;
std::string_view to_string(PlatformKind kind) noexcept;
/// Number of rotors: 8, 6, 4.
int rotor_count(PlatformKind kind) noexcept;
/// Dimension m of the actuated wrench: 6 (od) or 3 (pt, ma).
int actuated_dimension(PlatformKind kind) noexcept;
/// B with u = B u_p: identity (od) or the selection of rows Fx, Fy, Mz (pt, ma).
UnderactuationMatrix underactuation_matrix(PlatformKind kind) noexcept;

}  // namespace pendant::model
