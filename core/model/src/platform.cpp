#include "pendant/model/platform.hpp"

namespace pendant::model {

std::optional<PlatformKind> parse_platform(std::string_view name) noexcept {
  if (name == "od") return PlatformKind::kOmnidirectional;
  if (name == "pt") return PlatformKind::kPlanarThrust;
  if (name == "ma") return PlatformKind::kMinimalActuated;
  return std::nullopt;
}

std::string_view to_string(PlatformKind kind) noexcept {
  switch (kind) {
    case PlatformKind::kOmnidirectional:
      return "od";
    case PlatformKind::kPlanarThrust:
      return "pt";
    case PlatformKind::kMinimalActuated:
      return "ma";
  }
  return "?";
}

int rotor_count(PlatformKind kind) noexcept {
  switch (kind) {
    case PlatformKind::kOmnidirectional:
      return 8;
    case PlatformKind::kPlanarThrust:
      return 6;
    case PlatformKind::kMinimalActuated:
      return 4;
  }
  return 0;
}

int actuated_dimension(PlatformKind kind) noexcept {
  return kind == PlatformKind::kOmnidirectional ? 6 : 3;
}

UnderactuationMatrix underactuation_matrix(PlatformKind kind) noexcept {
  if (kind == PlatformKind::kOmnidirectional) return UnderactuationMatrix::Identity(6, 6);
  UnderactuationMatrix b = UnderactuationMatrix::Zero(6, 3);
  b(0, 0) = 1.0;  // Fx
  b(1, 1) = 1.0;  // Fy
  b(5, 2) = 1.0;  // Mz
  return b;
}

}  // namespace pendant::model
