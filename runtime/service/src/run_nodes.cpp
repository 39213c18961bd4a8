// parse_node, run_node and run_nodes (service_node.hpp): one node per process, or several as
// threads of one process (pendant-composed).
#include <pthread.h>

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "pendant/rt/clock.hpp"
#include "pendant/service/service_node.hpp"

namespace pendant::service {

ParsedNode parse_node(const ServiceKind& kind, std::vector<std::string> args,
                      const std::string& program) {
  ServiceOptions options;
  options.service = std::string(kind.name);
  CLI::App app{"Pendant " + options.service, program};
  add_service_options(app, options);
  auto node = kind.make(options);
  node->add_options(app);
  try {
    std::reverse(args.begin(), args.end());  // CLI11 takes a vector last argument first
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    // CLI11's message does not say whose command line it was (one of several nodes' here).
    if (e.get_exit_code() != 0) std::fprintf(stderr, "%s: ", program.c_str());
    return {nullptr, app.exit(e)};
  }
  if (options.instance.empty()) options.instance = options.service;
  node->mutable_options() = options;
  return {std::move(node), 0};
}

namespace {

/// configure(); a configuration error is printed naming the node. False on error.
bool configure_or_report(ServiceNode& node) {
  try {
    node.configure();
    return true;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", node.options().instance.c_str(), e.what());
    return false;
  }
}

/// A configured node: activate (unless --inactive), loop until a stop, shutdown. The status.
int run_configured(ServiceNode& node, dds::StopOnSignal& stop) {
  stop.attach(node.waitset());
  if (!node.options().start_inactive && !node.activate()) {
    std::fprintf(stderr, "%s: error: %s\n", node.options().instance.c_str(),
                 node.last_error().c_str());
    node.shutdown();
    stop.detach(node.waitset());
    return 1;
  }
  // What of the real-time setup took effect ("default scheduler" when nothing was asked or all of
  // it failed: the failures were warned about while configuring).
  std::string realtime;
  for (const auto& applied : node.realtime_report().applied)
    realtime += (realtime.empty() ? "" : ", ") + applied;
  std::fprintf(stderr, "%s: %s on %s domain %u (real-time: %s)\n", node.options().instance.c_str(),
               std::string(rt::to_string(node.state())).c_str(),
               std::string(dds::to_string(node.options().dds.vendor)).c_str(),
               node.options().dds.domain,
               realtime.empty() ? "default scheduler" : realtime.c_str());
  int status = 0;
  node.start_taking_chained_calls();
  try {
    while (!stop.requested() && !node.waitset().stopped()) {
      node.spin_once(node.waitset());
      node.run_pending();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", node.options().instance.c_str(), e.what());
    status = 1;
  }
  node.stop_taking_chained_calls();
  node.shutdown();
  stop.detach(node.waitset());  // the node (and its wait set) may be destroyed before `stop`
  return status;
}

}  // namespace

int run_node(ServiceNode& node, dds::StopOnSignal& stop) {
  if (!configure_or_report(node)) return 2;
  return run_configured(node, stop);
}

int run_nodes(std::vector<std::unique_ptr<ServiceNode>>& nodes, dds::StopOnSignal& stop) {
  if (nodes.size() == 1) return run_node(*nodes.front(), stop);
  // The start: node i configures once node i-1 has (a handoff under `mutex`, so configuration
  // code never runs on two threads at once); then all wait until every node is configured or one
  // failed. Blocking here is fine: nothing runs a loop yet.
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t configured = 0;  // nodes 0..configured-1 are configured
  bool failed = false;
  std::vector<dds::WaitSet*> waitsets;  // of the configured nodes: a node leaving stops them all
  std::vector<int> status(nodes.size(), 0);

  auto body = [&](std::size_t i) {
    ServiceNode& node = *nodes[i];
    // The thread carries the node's name in ps -L, top -H and /proc/PID/task (15 characters).
    pthread_setname_np(pthread_self(), node.options().instance.substr(0, 15).c_str());
    {
      std::unique_lock lock(mutex);
      changed.wait(lock, [&] { return configured == i || failed; });
      if (failed) return;  // an earlier node failed: this one is never configured
      const bool ok = configure_or_report(node);
      if (ok) {
        waitsets.push_back(&node.waitset());
        ++configured;
      } else {
        failed = true;
        status[i] = 2;
      }
      changed.notify_all();
      changed.wait(lock, [&] { return configured == nodes.size() || failed; });
      if (failed) {
        if (ok) node.shutdown();
        return;
      }
    }
    status[i] = run_configured(node, stop);
    // This node left its loop (a stop, or a failure): the process stops as one.
    std::lock_guard lock(mutex);
    for (auto* w : waitsets) w->stop();
  };

  std::vector<std::thread> threads;
  threads.reserve(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) threads.emplace_back(body, i);
  for (auto& t : threads) t.join();
  return *std::max_element(status.begin(), status.end());
}

}  // namespace pendant::service
