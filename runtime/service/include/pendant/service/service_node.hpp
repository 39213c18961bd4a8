// The frame every service's node fills in, and run_service(), the whole of a thin main():
//
//   int main(int argc, char** argv) {
//     return pendant::service::run_service<pendant::estimator::EstimatorNode>(argc, argv,
//     "estimator");
//   }
//
// run_service parses the shared command line (service_options.hpp) plus the node's own options,
// blocks SIGINT/SIGTERM for a clean stop, configures the node (a configuration error prints
// "<instance>: error: <message>" and exits with status 2 before anything is armed or published),
// activates it unless --inactive, then calls spin_once() until a stop is requested, publishes a
// final health report and shuts down.
//
// Several nodes in one process (pendant-composed, services/composed): parse_node() makes each from
// its own command line and run_nodes() runs them, each on a thread of its own with its own
// participant and the same lifecycle, one stop for all (see run_nodes).
//
// A node derives from ServiceNode and implements:
//   configure_node(root)  - read its config sections from `root`, create its readers/writers
//                           (participant() is ready), register health counters. Throw on error.
//   spin_once(waitset)    - wait for input (WaitSet::wait with a short timeout); a node whose work
//                           is not driven by its readers (plant_sim's clock) does its work here.
//   process_pending()     - take and handle what its readers hold, without waiting (the services).
// and optionally on_activate/on_deactivate (LifecycleNode) and add_options(app) for extra flags.
// The loop is spin_once(), then run_pending(): process_pending() and the health report.
// A node keeps no state outside its object (no globals): several run side by side in one process.
//
// Chaining (pendant-composed --chain): a node may be chained to the nodes that read what it
// writes. After its process_pending() it runs theirs on its own thread, right after its writes
// (both vendors deliver to a reader in the same process inside the write call), so a sample goes
// from imu_ingest to esc_output without a thread hand-off. A node's process_pending() never runs
// on two threads at once: run_pending() takes the node with an atomic flag; a caller that finds it
// taken leaves a mark and returns, and the holder runs process_pending() again before it lets go
// (no lock is waited for, nothing is left in a reader). The chain's head (chained, fed by none)
// takes its inputs from outside the process on the vendor's delivery thread (run_on_delivery).
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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
  /// The first half of one iteration of the loop (wait for input, see the header comment); must
  /// return within ~100 ms so stops are noticed.
  virtual void spin_once(dds::WaitSet& waitset) = 0;
  /// Takes and handles what the node's readers hold, without waiting. Called by run_pending()
  /// only, never on two threads at once.
  virtual void process_pending() {}

  /// The second half of one iteration: process_pending() and the health report, then the chained
  /// nodes' run_pending(). Safe from any thread (see "Chaining"); a node not yet looping or
  /// already stopped ignores a call from another thread.
  void run_pending();
  /// After each of this node's process_pending(), also run `next`'s (chaining; set before the
  /// nodes are configured).
  void chain_to(ServiceNode* next) {
    chained_.push_back(next);
    next->fed_by_chain_ = true;
  }
  /// Some node is chained to this one: its sample-path inputs come in its upstream's thread, so
  /// configure_node() leaves those readers off the wait set (a sample then wakes no thread; an
  /// input from outside the process waits for the node's own poll).
  bool fed_by_chain() const noexcept { return fed_by_chain_; }
  /// The first node of a chain: chained to others, fed by none (imu_ingest in the sample path).
  bool chain_head() const noexcept { return !chained_.empty() && !fed_by_chain_; }
  /// The chain's head calls this for its inputs from outside the process, in configure_node()
  /// instead of attaching them: run_pending() then runs on the vendor's thread that puts a sample
  /// into `reader` (Reader::on_data_available), so a sensor sample goes from that thread to
  /// esc_output's write on one thread. An exception there stops the node at its next loop.
  template <msg::TopicType T>
  void run_on_delivery(dds::Reader<T>& reader) {
    reader.on_data_available(&ServiceNode::on_delivery, this);
  }
  /// Between activation and shutdown (run_configured): calls from a chained upstream are taken.
  void start_taking_chained_calls() noexcept { looping_.store(true); }
  /// Stops taking calls and waits (spinning: only at a stop) for one in progress to finish.
  void stop_taking_chained_calls() noexcept;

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
  std::vector<ServiceNode*> chained_;
  bool fed_by_chain_ = false;
  std::atomic<bool> busy_{false};     ///< a thread is in process_pending()
  std::atomic<bool> pending_{false};  ///< a caller found busy_ set: run once more
  std::atomic<bool> looping_{false};
  std::atomic<bool> delivery_failure_claimed_{false};
  std::atomic<bool> delivery_failed_{false};  ///< on_delivery caught an exception (message below)
  std::string delivery_failure_;

  static void on_delivery(void* self) noexcept;

 public:
  const rt::RealtimeReport& realtime_report() const noexcept { return realtime_report_; }
};

/// One kind of service a process can run: its fixed name and how to make its node.
struct ServiceKind {
  std::string_view name;
  std::unique_ptr<ServiceNode> (*make)(ServiceOptions options);
};

template <typename Node>
constexpr ServiceKind service_kind(std::string_view name) {
  return {name, [](ServiceOptions options) -> std::unique_ptr<ServiceNode> {
            return std::make_unique<Node>(std::move(options));
          }};
}

/// A node made from its command line, or the exit status when there is none.
struct ParsedNode {
  std::unique_ptr<ServiceNode> node;  ///< null: exit with `status`
  int status = 0;  ///< 0 after --help, CLI11's code after a usage error (both printed)
};

/// Makes the node of `kind` from `args` (without the program name; the shared options of
/// service_options.hpp and the node's own), `program` naming it in usage messages. --help and usage
/// errors are printed as CLI11 prints them. @throws std::exception when the node cannot be made
/// (callers report it as a configuration error).
ParsedNode parse_node(const ServiceKind& kind, std::vector<std::string> args,
                      const std::string& program);

/// Runs one node on the calling thread until a stop: configure (an error is printed as
/// "<instance>: error: <message>", status 2), activate unless --inactive (a refusal: status 1),
/// spin_once() until `stop` or its wait set is stopped, shutdown. 0 after a clean stop; an
/// exception from the loop is printed and gives 1.
int run_node(ServiceNode& node, dds::StopOnSignal& stop);

/// Runs `nodes` in one process, each on a thread of its own (one node: on the calling thread, as
/// run_node). They are configured one after the other in the order given, each on its own thread
/// (the order of a start of separate processes: consumers first), and none is activated before all
/// are configured: a configuration error of any node ends the start (printed, naming the node; the
/// nodes configured before it are shut down, the later ones never configured) with status 2. Then
/// each activates and loops as run_node; `stop` (SIGINT/SIGTERM) stops them all, and so does any
/// node leaving its loop (an activation refused, an exception), so the process is one unit for its
/// supervisor. Returns the worst status: 2, else 1, else 0.
///
/// Real time: each node's services.<name>.realtime is applied on its own thread while it
/// configures, before its participant exists (ServiceNode::on_configure). The SCHED_FIFO priority
/// is the thread's own (and that of the threads it creates: Fast DDS's participant threads); the
/// CPU affinity too (sched_setaffinity of the calling thread); mlockall is the process' (any node
/// that asks locks the whole process). Cyclone DDS runs one domain per process whose threads
/// (receive, delivery, timed events) are created with the first participant: they take the first
/// configured node's settings.
int run_nodes(std::vector<std::unique_ptr<ServiceNode>>& nodes, dds::StopOnSignal& stop);

/// Runs a node of type Node (constructible from ServiceOptions) as the whole process. Returns the
/// exit status: 0 on a clean stop, 2 on a configuration error, 1 on any other failure.
template <typename Node>
int run_service(int argc, char** argv, const char* service_name) {
  // Block SIGINT/SIGTERM before any thread (DDS's included) exists.
  dds::StopOnSignal stop;
  try {
    auto parsed = parse_node(service_kind<Node>(service_name),
                             std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc),
                             argc > 0 ? argv[0] : service_name);
    if (!parsed.node) return parsed.status;
    return run_node(*parsed.node, stop);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", service_name, e.what());
    return 2;
  }
}

}  // namespace pendant::service
