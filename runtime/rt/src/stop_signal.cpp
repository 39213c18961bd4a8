#include "pendant/rt/stop_signal.hpp"

#include <pthread.h>
#include <signal.h>

#include <cerrno>

namespace pendant::rt {

namespace {
sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}
}  // namespace

StopSignal::StopSignal() {
  const sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  waiter_ = std::thread([this] {
    const sigset_t wait_set = stop_signals();
    int signo = 0;
    while (sigwait(&wait_set, &signo) != 0) {
    }
    fire(signo);
  });
}

StopSignal::~StopSignal() {
  if (!stop_requested()) request_stop();
  if (waiter_.joinable()) waiter_.join();
}

void StopSignal::request_stop() noexcept {
  // Wake the sigwait thread with a signal aimed at it alone; it then runs the callback.
  if (waiter_.joinable() && !stop_requested()) {
    internal_request_.store(true, std::memory_order_release);
    pthread_kill(waiter_.native_handle(), SIGTERM);
  }
}

void StopSignal::fire(int signo) {
  signal_.store(internal_request_.load(std::memory_order_acquire) ? 0 : signo,
                std::memory_order_release);
  stop_.store(true, std::memory_order_release);
  const std::lock_guard<std::mutex> lock(callback_mutex_);
  if (callback_ && !callback_done_) {
    callback_done_ = true;
    callback_();
  }
}

void StopSignal::on_stop(std::function<void()> callback) {
  const std::lock_guard<std::mutex> lock(callback_mutex_);
  callback_ = std::move(callback);
  if (stop_requested() && !callback_done_) {
    callback_done_ = true;
    callback_();
  }
}

}  // namespace pendant::rt
