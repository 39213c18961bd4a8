#include "pendant/rt/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace pendant::rt {

RealtimeConfig load_realtime_config(const config::ConfigNode& node) {
  node.check_keys({"lock_memory", "fifo_priority", "cpu_affinity", "required"});
  RealtimeConfig cfg;
  cfg.lock_memory = node.get<bool>("lock_memory", cfg.lock_memory);
  cfg.required = node.get<bool>("required", cfg.required);
  cfg.fifo_priority = node.get<int>("fifo_priority", cfg.fifo_priority);
  if (cfg.fifo_priority < 0 || cfg.fifo_priority > 99) {
    node.fail_at("fifo_priority", "must be 0 (off) or a SCHED_FIFO priority 1..99");
  }
  for (double cpu : node.get_vector("cpu_affinity", {})) {
    if (cpu < 0 || cpu >= CPU_SETSIZE || cpu != static_cast<int>(cpu)) {
      node.fail_at("cpu_affinity", "entries must be CPU numbers >= 0");
    }
    cfg.cpu_affinity.push_back(static_cast<int>(cpu));
  }
  return cfg;
}

namespace {
// Touch a stack region once so later page faults do not happen inside the loop.
void prefault_stack() {
  constexpr std::size_t kBytes = 256 * 1024;
  unsigned char buffer[kBytes];
  volatile unsigned char* touch = buffer;  // volatile: the writes must not be optimised away
  for (std::size_t i = 0; i < kBytes; i += 4096) touch[i] = 0;
}
}  // namespace

RealtimeReport apply_realtime(const RealtimeConfig& cfg) {
  RealtimeReport report;
  auto failed = [&](const std::string& what, int err) {
    report.failures.push_back(what + ": " + std::strerror(err));
  };
  if (cfg.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      prefault_stack();
      report.applied.emplace_back("mlockall");
    } else {
      failed("mlockall", errno);
    }
  }
  if (!cfg.cpu_affinity.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    std::string list;
    for (int cpu : cfg.cpu_affinity) {
      CPU_SET(static_cast<std::size_t>(cpu), &set);
      if (!list.empty()) list += ',';
      list += std::to_string(cpu);
    }
    if (sched_setaffinity(0, sizeof(set), &set) == 0) {
      report.applied.push_back("affinity " + list);
    } else {
      failed("sched_setaffinity " + list, errno);
    }
  }
  if (cfg.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = cfg.fifo_priority;
    if (const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); err == 0) {
      report.applied.push_back("SCHED_FIFO " + std::to_string(cfg.fifo_priority));
    } else {
      failed("SCHED_FIFO " + std::to_string(cfg.fifo_priority), err);
    }
  }
  if (cfg.required && !report.failures.empty()) {
    std::string all;
    for (const auto& f : report.failures) {
      if (!all.empty()) all += "; ";
      all += f;
    }
    throw std::runtime_error(
        "real-time setup failed (realtime.required is true): " + all +
        " (run as root or grant CAP_SYS_NICE/CAP_IPC_LOCK, or set required: false)");
  }
  return report;
}

}  // namespace pendant::rt
