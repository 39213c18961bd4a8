#include "pendant/allocation/geometry.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>
#include <string>

namespace pendant::allocation {

BodyAllocationMatrix omnidirectional_matrix(double arm_m, double tilt_rad) {
  constexpr double kPi = 3.14159265358979323846;
  constexpr int tangential_sense[8] = {1, -1, 1, -1, 1, -1, 1, -1};
  constexpr int vertical_sense[8] = {1, 1, -1, -1, 1, 1, -1, -1};
  BodyAllocationMatrix a(6, 8);
  for (int i = 0; i < 8; ++i) {
    const double azimuth = static_cast<double>(i) * kPi / 4.0;
    const Eigen::Vector3d position =
        arm_m * Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0);
    const Eigen::Vector3d tangent(-std::sin(azimuth), std::cos(azimuth), 0.0);
    const Eigen::Vector3d direction =
        std::cos(tilt_rad) * tangential_sense[i] * tangent +
        std::sin(tilt_rad) * vertical_sense[i] * Eigen::Vector3d::UnitZ();
    a.col(i).head<3>() = direction;
    a.col(i).tail<3>() = position.cross(direction);
  }
  return a;
}

PlatformGeometry make_geometry(model::PlatformKind kind, double max_thrust_n) {
  if (!std::isfinite(max_thrust_n) || max_thrust_n <= 0.0) {
    throw std::invalid_argument("max_thrust_n: " + std::to_string(max_thrust_n) +
                                ": must be finite and > 0");
  }
  PlatformGeometry g{kind, {}, {}, max_thrust_n};
  switch (kind) {
    case model::PlatformKind::kOmnidirectional:
      g.body = omnidirectional_matrix();
      g.actuated = g.body;
      return g;
    case model::PlatformKind::kPlanarThrust:
      g.actuated.resize(3, 6);
      // Paper eq. (A_p), rows [Fx, Fy, Mz], as printed.
      g.actuated << 1, 1, -0.5, -0.5, -0.5, -0.5,  //
          0, 0, 0.86, 0.86, -0.86, -0.86,          //
          0.4, -0.4, 0.4, -0.4, -0.4, 0.4;
      break;
    case model::PlatformKind::kMinimalActuated:
      g.actuated.resize(3, 4);
      // Paper eq. (A_m), rows [Fx, Fy, Mz], as printed.
      g.actuated << 0, 1, 0, -1,  //
          -1, 0, 1, 0,            //
          -0.4, 0.4, -0.4, 0.4;
      break;
  }
  g.body = model::underactuation_matrix(kind) * g.actuated;
  return g;
}

}  // namespace pendant::allocation
