// Real-time process setup shared by every service and plant_sim: memory locking, SCHED_FIFO
// priority and CPU affinity, from the `realtime:` section of a service's config.
//
//   realtime:
//     lock_memory: true        # mlockall(MCL_CURRENT | MCL_FUTURE) + prefault the stack
//     fifo_priority: 80        # SCHED_FIFO priority 1..99 for the calling thread; 0 = leave as is
//     cpu_affinity: [1]        # CPUs the process may run on; empty = leave as is
//     required: false          # true: failing to apply any of these is a configuration error
//
// Call apply_realtime() once while configuring, from the thread that runs the loop, before any
// DDS participant exists: threads created afterwards (the vendors' receive and delivery threads)
// inherit the priority, the affinity and the memory lock (ServiceNode::on_configure does so). On
// a developer machine without CAP_SYS_NICE the defaults (all off) keep working.
#pragma once

#include <string>
#include <vector>

#include "pendant/config/config_node.hpp"

namespace pendant::rt {

struct RealtimeConfig {
  bool lock_memory = false;
  int fifo_priority = 0;          ///< 0: keep the default scheduler
  std::vector<int> cpu_affinity;  ///< empty: keep the inherited mask
  bool required = false;          ///< a failure throws instead of being reported
};

struct RealtimeReport {
  std::vector<std::string> applied;   ///< e.g. "mlockall", "SCHED_FIFO 80", "affinity 1"
  std::vector<std::string> failures;  ///< what could not be applied and why (errno text)
};

/// Reads the `realtime` mapping. @throws config::ConfigError on unknown keys or bad values.
RealtimeConfig load_realtime_config(const config::ConfigNode& node);

/// Applies `cfg` to the process (memory lock, affinity) and the calling thread (priority).
/// @throws std::runtime_error when cfg.required and something failed; otherwise failures are
/// returned in the report for the caller's health topic / log.
RealtimeReport apply_realtime(const RealtimeConfig& cfg);

}  // namespace pendant::rt
