// esc_output's decisions (core/actuation, no DDS types) as the IDL enums of MotorThrusts
// (idl/actuation.idl). Exhaustive switches: a new enumerator on either side fails the build
// (-Werror=switch) until it is mapped here.
#pragma once

#include "pendant/actuation/esc_output_logic.hpp"
#include "pendant/msg/actuation.hpp"

namespace pendant::esc_output {

constexpr msg::ArmState to_wire(actuation::ArmState s) noexcept {
  switch (s) {
    case actuation::ArmState::kDisarmed:
      return msg::ArmState::ARM_DISARMED;
    case actuation::ArmState::kArmed:
      return msg::ArmState::ARM_ARMED;
    case actuation::ArmState::kFailsafe:
      return msg::ArmState::ARM_FAILSAFE;
  }
  return msg::ArmState::ARM_FAILSAFE;  // unreachable; the safe reading
}

constexpr msg::ZeroReason to_wire(actuation::ZeroReason r) noexcept {
  switch (r) {
    case actuation::ZeroReason::kNone:
      return msg::ZeroReason::ZERO_NONE;
    case actuation::ZeroReason::kDisarmed:
      return msg::ZeroReason::ZERO_DISARMED;
    case actuation::ZeroReason::kNoCommandYet:
      return msg::ZeroReason::ZERO_NO_COMMAND_YET;
    case actuation::ZeroReason::kCommandTimeout:
      return msg::ZeroReason::ZERO_COMMAND_TIMEOUT;
    case actuation::ZeroReason::kStaleSource:
      return msg::ZeroReason::ZERO_STALE_SOURCE;
    case actuation::ZeroReason::kNonFiniteCommand:
      return msg::ZeroReason::ZERO_NON_FINITE_COMMAND;
    case actuation::ZeroReason::kFailsafe:
      return msg::ZeroReason::ZERO_FAILSAFE;
  }
  return msg::ZeroReason::ZERO_FAILSAFE;  // unreachable
}

}  // namespace pendant::esc_output
