#include "pendant/rt/lifecycle.hpp"

namespace pendant::rt {

std::string_view to_string(LifecycleState state) noexcept {
  switch (state) {
    case LifecycleState::kUnconfigured:
      return "unconfigured";
    case LifecycleState::kInactive:
      return "inactive";
    case LifecycleState::kActive:
      return "active";
    case LifecycleState::kFinalized:
      return "finalized";
  }
  return "?";
}

void LifecycleNode::enter(LifecycleState next) {
  const LifecycleState from = state_;
  state_ = next;
  on_state_changed(from, next);
}

void LifecycleNode::configure() {
  if (state_ != LifecycleState::kUnconfigured) {
    last_error_ = "configure refused: state is " + std::string(to_string(state_));
    return;
  }
  on_configure();  // throws on a configuration error; the state stays Unconfigured
  last_error_.clear();
  enter(LifecycleState::kInactive);
}

bool LifecycleNode::activate() {
  if (state_ != LifecycleState::kInactive) {
    last_error_ = "activate refused: state is " + std::string(to_string(state_));
    return false;
  }
  std::string error;
  if (!on_activate(error)) {
    last_error_ = "activate failed: " + error;
    return false;
  }
  enter(LifecycleState::kActive);
  return true;
}

bool LifecycleNode::deactivate() {
  if (state_ != LifecycleState::kActive) {
    last_error_ = "deactivate refused: state is " + std::string(to_string(state_));
    return false;
  }
  on_deactivate();
  enter(LifecycleState::kInactive);
  return true;
}

bool LifecycleNode::cleanup() {
  if (state_ != LifecycleState::kInactive) {
    last_error_ = "cleanup refused: state is " + std::string(to_string(state_));
    return false;
  }
  on_cleanup();
  enter(LifecycleState::kUnconfigured);
  return true;
}

void LifecycleNode::shutdown() {
  if (state_ == LifecycleState::kFinalized) return;
  if (state_ == LifecycleState::kActive) deactivate();
  on_shutdown();
  enter(LifecycleState::kFinalized);
}

}  // namespace pendant::rt
