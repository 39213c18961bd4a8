// The frame every service's node fills in, and run_service(), the whole of a thin main():
//
//   int main(int argc, char** argv) {
//     return pendant::service::run_service<pendant::estimator::EstimatorNode>(argc, argv,
//     "estimator");
//   }
//
// run_service parses the shared command line (service_options.hpp) plus the node's own options,
// blocks SIGINT/SIGTERM for a clean stop, configures the node (a configuration error prints
// "<service>: error: <message>" and exits with status 2 before anything is armed or published),
// activates it unless --inactive, then calls spin_once() until a stop is requested, publishes a
// final health report and shuts down.
//
// A node derives from ServiceNode and implements:
//   configure_node(root)  - read its config sections from `root`, create its readers/writers
//                           (participant() is ready), register health counters. Throw on error.
//   spin_once(waitset)    - wait for input (WaitSet::wait with a short timeout) and process it.
// and optionally on_activate/on_deactivate (LifecycleNode) and add_options(app) for extra flags.
#pragma once

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <string>

#include "pendant/config/config_node.hpp"
#include "pendant/dds/dds.hpp"
#include "pendant/rt/lifecycle.hpp"
#include "pendant/rt/realtime.hpp"
#include "pendant/service/health_reporter.hpp"
#include "pendant/service/service_options.hpp"

namespace pendant::service {

/// Top-level sections of the stack's YAML file; any other top-level key is an error in every
/// service (so a typo is caught by whichever service reads the file first).
inline constexpr std::string_view kConfigSections[] = {
    "platform", "model",      "ingest",  "sensors",   "estimator",
    "control",  "esc_output", "esc_sim", "plant_sim", "services"};

class ServiceNode : public rt::LifecycleNode {
 public:
  explicit ServiceNode(ServiceOptions options) : options_(std::move(options)) {}

  /// Extra command-line options of this service (called before parsing).
  virtual void add_options(CLI::App& app) { (void)app; }
  /// One iteration of the loop; must return within ~100 ms so stops are noticed.
  virtual void spin_once(dds::WaitSet& waitset) = 0;

  const ServiceOptions& options() const noexcept { return options_; }
  ServiceOptions& mutable_options() noexcept { return options_; }
  dds::Participant& participant() { return *participant_; }
  HealthReporter& health() { return *health_; }
  /// The wait set spin_once() receives; attach readers to it in configure_node().
  dds::WaitSet& waitset() { return *waitset_; }
  /// This service's own section of `services:` (realtime, health_rate_hz, ...).
  const config::ConfigNode& service_config() const { return *service_config_; }

 protected:
  /// Reads the node's sections and creates its DDS entities. Throw config::ConfigError (or
  /// std::exception with a clear message) on error.
  virtual void configure_node(const config::ConfigNode& root) = 0;
  /// Extra keys this service accepts under services.<name> besides realtime and health_rate_hz.
  virtual std::vector<std::string> extra_service_keys() const { return {}; }

  void on_configure() final;
  void on_state_changed(rt::LifecycleState from, rt::LifecycleState to) override;

 private:
  ServiceOptions options_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<HealthReporter> health_;
  std::unique_ptr<dds::WaitSet> waitset_;
  std::optional<config::ConfigNode> service_config_;
  rt::RealtimeReport realtime_report_;

 public:
  const rt::RealtimeReport& realtime_report() const noexcept { return realtime_report_; }
};

/// Runs a node of type Node (constructible from ServiceOptions) as the whole process. Returns the
/// exit status: 0 on a clean stop, 2 on a configuration error, 1 on any other failure.
int run_node(ServiceNode& node, dds::StopOnSignal& stop);

template <typename Node>
int run_service(int argc, char** argv, const char* service_name) {
  // Block SIGINT/SIGTERM before any thread (DDS's included) exists.
  dds::StopOnSignal stop;
  ServiceOptions options;
  options.service = service_name;
  CLI::App app{std::string("Pendant ") + service_name};
  add_service_options(app, options);
  try {
    auto node = std::make_unique<Node>(options);
    node->add_options(app);
    app.parse(argc, argv);
    if (options.instance.empty()) options.instance = options.service;
    node->mutable_options() = options;
    return run_node(*node, stop);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", service_name, e.what());
    return 2;
  }
}

}  // namespace pendant::service
