// The lifecycle every Pendant service follows (after ros2_control / ROS 2 managed nodes).
//
//   Unconfigured --configure()--> Inactive --activate()--> Active
//        ^                          |   ^                     |
//        +-------cleanup()----------+   +----deactivate()-----+
//   any state --shutdown()--> Finalized
//
// What each state allows:
// - Unconfigured: nothing has been read or created. configure() reads and validates the config
//   file (a bad file throws here, before any DDS entity or CAN socket exists, so nothing can be
//   armed on bad configuration) and creates the DDS participant, readers and writers.
// - Inactive: inputs are received and validated, counters and the health topic are live, but the
//   service publishes no outputs that move the platform (esc_output commands zero thrust; the
//   controller publishes no wrench). Safe to inspect.
// - Active: the full loop runs and publishes its outputs.
// - Finalized: the process is about to exit; entities are released.
//
// A transition that fails leaves the previous state and records the error (last_error()). Invalid
// transitions (activate() from Unconfigured, ...) are refused and return false.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace pendant::rt {

enum class LifecycleState : std::uint8_t {
  kUnconfigured = 0,
  kInactive = 1,
  kActive = 2,
  kFinalized = 3
};

std::string_view to_string(LifecycleState state) noexcept;

/// Base class of a service's node: derive, implement the on_* hooks, drive with the transitions.
class LifecycleNode {
 public:
  virtual ~LifecycleNode() = default;

  LifecycleState state() const noexcept { return state_; }
  const std::string& last_error() const noexcept { return last_error_; }

  /// Unconfigured -> Inactive. Exceptions from on_configure() propagate (configuration errors
  /// must stop the process with a clear message); the state stays Unconfigured.
  void configure();
  /// Inactive -> Active. Returns false (and keeps the state) if refused or on_activate() failed.
  bool activate();
  /// Active -> Inactive.
  bool deactivate();
  /// Inactive -> Unconfigured.
  bool cleanup();
  /// Any -> Finalized (deactivates first when active).
  void shutdown();

 protected:
  /// Reads config, creates entities. Throw with a user-facing message on error.
  virtual void on_configure() = 0;
  /// Return false with a reason in `error` to refuse activation.
  virtual bool on_activate(std::string& error) {
    (void)error;
    return true;
  }
  virtual void on_deactivate() {}
  virtual void on_cleanup() {}
  virtual void on_shutdown() {}
  /// Called after every successful transition (e.g. to publish health at once).
  virtual void on_state_changed(LifecycleState from, LifecycleState to) {
    (void)from;
    (void)to;
  }

 private:
  void enter(LifecycleState next);
  LifecycleState state_ = LifecycleState::kUnconfigured;
  std::string last_error_;
};

}  // namespace pendant::rt
