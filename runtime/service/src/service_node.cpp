#include "pendant/service/service_node.hpp"

#include <algorithm>
#include <stdexcept>
#include <thread>

#include "pendant/rt/clock.hpp"

namespace pendant::service {

void ServiceNode::on_configure() {
  if (options_.config_path.empty()) {
    throw config::ConfigError(
        "no configuration file: pass --config FILE or set PENDANT_CONFIG "
        "(deploy/config/pendant.yaml "
        "is the default in the source tree)");
  }
  const auto root = config::ConfigNode::load_file(options_.config_path.string());
  root.check_keys(std::vector<std::string>(std::begin(kConfigSections), std::end(kConfigSections)));
  const auto services = root.child("services");
  service_config_ = services.child(options_.service);
  std::vector<std::string> keys = {"realtime", "health_rate_hz"};
  for (auto& k : extra_service_keys()) keys.push_back(std::move(k));
  service_config_->check_keys(keys);
  const double health_rate = service_config_->get_checked(
      "health_rate_hz", 4.0, [](double v) { return v > 0.0 && v <= 100.0; },
      "must be in (0, 100] Hz");
  const auto realtime = rt::load_realtime_config(service_config_->child("realtime"));

  // Before the participant: the DDS vendors' receive, delivery and event threads are created with
  // it and inherit this thread's SCHED_FIFO priority, CPU affinity and memory lock (Fast DDS 2.9
  // has no thread settings of its own); the loop thread is this one.
  realtime_report_ = rt::apply_realtime(realtime);
  participant_ = std::make_unique<dds::Participant>(options_.dds);
  health_ = std::make_unique<HealthReporter>(*participant_, options_.instance, health_rate);
  waitset_ = std::make_unique<dds::WaitSet>(*participant_);
  configure_node(root);
  for (const auto& failure : realtime_report_.failures) {
    std::fprintf(stderr, "%s: warning: real-time setup: %s\n", options_.instance.c_str(),
                 failure.c_str());
  }
}

void ServiceNode::on_delivery(void* self) noexcept {
  auto* node = static_cast<ServiceNode*>(self);
  try {
    node->run_pending();
  } catch (const std::exception& e) {
    // Not across the vendor's C callback: the node's own loop throws it (run_pending, below).
    // The first failure only (two readers' listeners may fail at once).
    if (!node->delivery_failure_claimed_.exchange(true)) {
      node->delivery_failure_ = e.what();
      node->delivery_failed_.store(true);
    }
  }
}

void ServiceNode::run_pending() {
  if (delivery_failed_.load()) {
    throw std::runtime_error("on the DDS vendor's delivery thread: " + delivery_failure_);
  }
  pending_.store(true);
  while (pending_.load()) {
    if (busy_.exchange(true)) return;  // the holder sees pending_ and runs again
    if (!looping_.load()) {            // not activated yet, or stopped: its own thread only
      busy_.store(false);
      return;
    }
    pending_.store(false);
    try {
      process_pending();
      health_->maybe_publish(state(), rt::monotonic_ns());
    } catch (...) {
      busy_.store(false);  // the loop that catches it stops the process; let its shutdown proceed
      throw;
    }
    busy_.store(false);
    for (ServiceNode* next : chained_) next->run_pending();
  }
}

void ServiceNode::stop_taking_chained_calls() noexcept {
  looping_.store(false);
  // Take busy_ for good: a call in progress finishes first, later ones return at once.
  while (busy_.exchange(true)) std::this_thread::yield();
}

void ServiceNode::on_state_changed(rt::LifecycleState /*from*/, rt::LifecycleState to) {
  if (health_) health_->publish(to, rt::monotonic_ns());
}

}  // namespace pendant::service
