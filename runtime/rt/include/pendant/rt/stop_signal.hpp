// Clean shutdown on SIGINT and SIGTERM for every executable.
//
// StopSignal blocks SIGINT/SIGTERM in the calling thread (create it first in main(), before other
// threads exist, so they inherit the mask) and waits for them on a small dedicated thread with
// sigwait(). When one arrives it sets the flag and runs the optional callback on that thread
// (e.g. to trigger a DDS guard condition so a blocked wait returns at once). Nothing runs inside
// an async signal handler, so the callback may do ordinary work.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <thread>

namespace pendant::rt {

class StopSignal {
 public:
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  /// True once SIGINT or SIGTERM arrived or request_stop() was called.
  bool stop_requested() const noexcept { return stop_.load(std::memory_order_acquire); }
  /// Signal number that stopped us (0 if none or request_stop()).
  int signal_number() const noexcept { return signal_.load(std::memory_order_acquire); }
  /// Runs `callback` once when a stop is requested (immediately if it already was).
  void on_stop(std::function<void()> callback);
  /// Requests a stop from inside the program (same effect as SIGTERM).
  void request_stop() noexcept;

 private:
  void fire(int signo);

  std::atomic<bool> stop_{false};
  std::atomic<int> signal_{0};
  std::atomic<bool> internal_request_{false};
  std::mutex callback_mutex_;  // guards callback_ between on_stop() and the waiter thread
  std::function<void()> callback_;
  bool callback_done_ = false;
  std::thread waiter_;
};

}  // namespace pendant::rt
