// pendantctl: talks to the running Pendant stack over DDS.
//
//   pendantctl status [--once]                  live table (like top): services, active controller,
//                                               ESC telemetry, per-hop latency, counters
//   pendantctl controller lqr|pdplus            swap the controller (answered on active_controller)
//   pendantctl arm | disarm                     operator arming; waits until esc_output reports it
//   pendantctl disturb --wrench Fx,Fy,Fz,Mx,My,Mz [--duration S] [--step]
//   pendantctl wait --ready svc,svc,... [--timeout S]   exit 0 once each reports active
//   pendantctl snapshot --out FILE [--listen S] [--until svc,svc,...]
//                                               newest health of every service as JSON; with
//                                               --until, written once each of those services'
//                                               health and the active controller arrived (at
//                                               most S after the start)
//   pendantctl session                          commands from stdin (arm, disarm, controller NAME)
//                                               through one participant that stays discovered;
//                                               sends the operator heartbeat while it runs
//   pendantctl heartbeat [--duration S]         the operator heartbeat alone (the ground link for
//                                               esc_output.ground_link_timeout_ms), until stopped
//
// Exit status: 0 ok, 2 usage or DDS setup error, 3 refused by the stack, 4 no answer in time.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "esc_view.hpp"
#include "pendant/config/number_list.hpp"
#include "pendant/dds/dds.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/service/health_reporter.hpp"
#include "stack_view.hpp"

namespace pendant::ctl {
namespace {

using service::copy_text;
using service::text_of;
using namespace std::chrono_literals;

constexpr int kExitRefused = 3;
constexpr int kExitNoAnswer = 4;
constexpr std::uint64_t kHealthMaxAgeNs = 2'000'000'000;  // 2 s: a service that stopped reporting

std::uint64_t new_request_id() {
  std::random_device rd;
  return (static_cast<std::uint64_t>(rd()) << 32) ^ rt::monotonic_ns();
}

msg::SampleHeader header_now(std::uint64_t seq) {
  msg::SampleHeader h{};
  h.timestamp_sample = rt::monotonic_ns();
  h.timestamp = h.timestamp_sample;
  h.seq = seq;
  return h;
}

/// Waits until `writer` has matched at least one reader (or the timeout), so the first sample is
/// not published into the void while discovery is still running.
template <typename W>
bool wait_matched(W& writer, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (writer.status().matched_readers == 0) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(10ms);
  }
  return true;
}

void sleep_polling(StackView& view, std::chrono::milliseconds d) {
  const auto end = std::chrono::steady_clock::now() + d;
  while (std::chrono::steady_clock::now() < end) {
    view.poll();
    std::this_thread::sleep_for(20ms);
  }
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

/// The operator's arming link: the arm writer and esc_output's MotorThrusts, which carry the
/// answer.
class ArmLink {
 public:
  explicit ArmLink(dds::Participant& p)
      : arm_writer_(p.create_writer<msg::ArmCommand>("state")),
        // esc_output answers on MotorThrusts.arm_state (at least at its keepalive rate).
        thrusts_(p.create_reader<msg::MotorThrusts>("stream")) {}

  /// Arms or disarms; returns once esc_output reports the new state. Waiting for that answer, not
  /// for a matched reader, matters: plant_sim reads the arm topic too, and a slower-discovering
  /// esc_output (Fast DDS) would miss a command written as soon as the first reader matched.
  /// `written_ns` gets the command's header.timestamp (CLOCK_MONOTONIC of its first write).
  int arm(bool arm, double timeout_s, std::uint64_t* written_ns = nullptr) {
    const auto timeout = std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
    if (!wait_matched(arm_writer_, timeout)) {
      std::fprintf(stderr, "pendantctl: nobody (esc_output) is listening for arm commands\n");
      return kExitNoAnswer;
    }
    msg::MotorThrusts t;
    while (thrusts_.take(t)) {  // answers from before this command do not count
    }
    msg::ArmCommand cmd{};
    cmd.header = header_now(0);
    cmd.request_id = new_request_id();
    cmd.arm = arm;
    if (written_ns != nullptr) *written_ns = cmd.header.timestamp;
    const msg::ArmState wanted = arm ? msg::ArmState::ARM_ARMED : msg::ArmState::ARM_DISARMED;
    const auto end = std::chrono::steady_clock::now() + timeout;
    auto next_write = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < end) {
      if (std::chrono::steady_clock::now() >= next_write) {
        arm_writer_.write(
            cmd);  // repeated until answered: a reader that matched late still gets it
        next_write += 200ms;
      }
      while (thrusts_.take(t)) {
        if (t.arm_state == wanted) {
          std::printf("%s\n", arm ? "armed" : "disarmed");
          return 0;
        }
      }
      std::this_thread::sleep_for(1ms);
    }
    std::fprintf(stderr, "pendantctl: esc_output did not report %s within %.1f s\n",
                 arm ? "armed" : "disarmed", timeout_s);
    return kExitNoAnswer;
  }

  /// esc_output's reports arrive and the arm writer has a matched reader (takes the reports).
  bool connected() {
    msg::MotorThrusts t;
    while (thrusts_.take(t)) heard_ = true;
    return heard_ && arm_writer_.status().matched_readers > 0;
  }

 private:
  dds::Writer<msg::ArmCommand> arm_writer_;
  dds::Reader<msg::MotorThrusts> thrusts_;
  bool heard_ = false;
};

/// The operator's controller-switch link: the request writer and the controller's answers.
class SwitchLink {
 public:
  explicit SwitchLink(dds::Participant& p)
      : switch_writer_(p.create_writer<msg::ControllerSwitchRequest>("event")),
        active_(p.create_reader<msg::ActiveController>("state")) {}

  /// Asks the controller(s) to switch to `name`; 0 when accepted, kExitRefused with the reason.
  int controller(const std::string& name, double timeout_s, std::uint64_t* written_ns = nullptr) {
    const auto timeout = std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
    if (!wait_matched(switch_writer_, timeout)) {
      std::fprintf(stderr, "pendantctl: no controller is listening for switch requests\n");
      return kExitNoAnswer;
    }
    msg::ControllerSwitchRequest req{};
    req.header = header_now(0);
    req.request_id = new_request_id();
    copy_text(req.controller_name, name);
    if (written_ns != nullptr) *written_ns = req.header.timestamp;
    const auto end = std::chrono::steady_clock::now() + timeout;
    auto next_write = std::chrono::steady_clock::now();
    msg::ActiveController state;
    while (std::chrono::steady_clock::now() < end) {
      if (std::chrono::steady_clock::now() >= next_write) {
        // Repeated until answered, as arm(): this writer may see the controller's reader matched
        // before that reader has matched this writer, and a volatile reader drops what came
        // earlier. The same request id again is idempotent (the same law requested again).
        switch_writer_.write(req);
        next_write += 200ms;
      }
      while (active_.take(state)) {
        if (state.last_request_id != req.request_id) continue;
        if (state.last_request_accepted) {
          std::printf("controller: %s\n", std::string(text_of(state.controller_name)).c_str());
          return 0;
        }
        std::fprintf(stderr, "pendantctl: controller '%s' refused: %s (still running: %s)\n",
                     name.c_str(), std::string(text_of(state.last_request_reason)).c_str(),
                     std::string(text_of(state.controller_name)).c_str());
        return kExitRefused;
      }
      std::this_thread::sleep_for(1ms);
    }
    std::fprintf(stderr, "pendantctl: no answer to the switch request within %.1f s\n", timeout_s);
    return kExitNoAnswer;
  }

  bool connected() { return switch_writer_.status().matched_readers > 0; }

 private:
  dds::Writer<msg::ControllerSwitchRequest> switch_writer_;
  dds::Reader<msg::ActiveController> active_;
};

/// The operator heartbeat (idl/commands.idl OperatorHeartbeat) from a thread of its own, every
/// kPeriodMs while the object lives: the ground link that esc_output watches when
/// esc_output.ground_link_timeout_ms is configured.
class Heartbeat {
 public:
  static constexpr std::uint32_t kPeriodMs = 200;
  explicit Heartbeat(dds::Participant& p)
      : writer_(p.create_writer<msg::OperatorHeartbeat>("event")), id_(new_request_id()) {
    thread_ = std::thread([this] { run(); });
  }
  ~Heartbeat() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;

 private:
  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (std::uint64_t seq = 0; !stop_; ++seq) {
      msg::OperatorHeartbeat hb{};
      hb.header = header_now(seq);
      hb.operator_id = id_;
      hb.period_ms = kPeriodMs;
      writer_.write(hb);
      wake_.wait_for(lock, std::chrono::milliseconds(kPeriodMs), [this] { return stop_; });
    }
  }
  dds::Writer<msg::OperatorHeartbeat> writer_;
  std::uint64_t id_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

int cmd_heartbeat(dds::Participant& p, double duration_s) {
  Heartbeat hb(p);
  std::printf("sending the operator heartbeat every %u ms%s\n", Heartbeat::kPeriodMs,
              duration_s > 0 ? "" : " until stopped");
  std::fflush(stdout);
  if (duration_s > 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(duration_s * 1000)));
  } else {
    for (;;) std::this_thread::sleep_for(1h);  // until SIGINT / SIGTERM ends the process
  }
  return 0;
}

/// Both links, kept alive by `session`, so a command later written from it reaches the stack
/// without a fresh participant's discovery (hundreds of ms to a user-mode-linux guest). A one-shot
/// command creates only the link it needs and discovers the stack first.
struct Operator {
  explicit Operator(dds::Participant& p) : arming(p), switching(p) {}

  /// True once esc_output's reports arrive and both writers have a matched reader.
  bool connected(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
    while (std::chrono::steady_clock::now() < end) {
      const bool arm_up = arming.connected();  // polled first: it takes the reports every round
      if (arm_up && switching.connected()) return true;
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }

  ArmLink arming;
  SwitchLink switching;
};

int cmd_controller(dds::Participant& p, const std::string& name, double timeout_s) {
  SwitchLink link(p);
  return link.controller(name, timeout_s);
}

int cmd_arm(dds::Participant& p, bool arm, double timeout_s) {
  ArmLink link(p);
  return link.arm(arm, timeout_s);
}

/// `pendantctl session`: one operator participant kept alive, commands from stdin, one per line:
/// `arm`, `disarm`, `controller NAME`. Prints `ready` once connected to the stack, then for each
/// command its usual answer followed by `done <verb> <status> <write CLOCK_MONOTONIC ns>`, and ends
/// at end of input (or `quit`). For scripts that time commands (the launcher's --event) and for an
/// operator who wants a disarm that does not wait for DDS discovery.
int cmd_session(dds::Participant& p, double timeout_s) {
  Heartbeat heartbeat(p);
  Operator op(p);
  if (!op.connected(timeout_s)) {
    std::fprintf(stderr,
                 "pendantctl: session: esc_output and the controller not found within %.1f s\n",
                 timeout_s);
    return kExitNoAnswer;
  }
  std::printf("ready\n");
  std::fflush(stdout);
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream words(line);
    std::string verb;
    std::string arg;
    words >> verb >> arg;
    if (verb.empty()) continue;
    if (verb == "quit") break;
    std::uint64_t written_ns = 0;
    int rc = 2;
    if (verb == "arm" || verb == "disarm") {
      rc = op.arming.arm(verb == "arm", timeout_s, &written_ns);
    } else if (verb == "controller" && !arg.empty()) {
      rc = op.switching.controller(arg, timeout_s, &written_ns);
    } else {
      std::fprintf(stderr,
                   "pendantctl: session: '%s': expected arm, disarm, controller NAME or quit\n",
                   line.c_str());
    }
    std::printf("done %s %d %llu\n", verb.c_str(), rc, static_cast<unsigned long long>(written_ns));
    std::fflush(stdout);
  }
  return 0;
}

int cmd_disturb(dds::Participant& p, const std::string& wrench_text, double duration_s, bool step,
                double timeout_s) {
  std::vector<double> w;
  try {
    w = config::parse_number_list(wrench_text, "--wrench (Fx,Fy,Fz,Mx,My,Mz in N, N m)", 6);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "pendantctl: %s\n", e.what());
    return 2;
  }
  auto writer = p.create_writer<msg::DisturbanceCommand>("event");
  if (!wait_matched(writer, std::chrono::milliseconds(static_cast<int>(timeout_s * 1000)))) {
    std::fprintf(stderr, "pendantctl: plant_sim is not listening for disturbances\n");
    return kExitNoAnswer;
  }
  msg::DisturbanceCommand cmd{};
  cmd.header = header_now(0);
  cmd.request_id = new_request_id();
  cmd.shape =
      step ? msg::DisturbanceShape::DISTURBANCE_STEP : msg::DisturbanceShape::DISTURBANCE_IMPULSE;
  for (std::size_t i = 0; i < 6; ++i) cmd.wrench_b[i] = w[i];
  cmd.duration_ns = static_cast<std::uint64_t>(duration_s * 1e9);
  cmd.start_time = 0;  // on receipt: a time of this host's clock means nothing to plant_sim's host
  writer.write(cmd);
  std::this_thread::sleep_for(200ms);
  std::printf("disturbance sent\n");
  return 0;
}

int cmd_wait(dds::Participant& p, const std::string& list, double timeout_s) {
  StackView view(p);
  const auto names = split(list);
  const auto end = std::chrono::steady_clock::now() +
                   std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < end) {
    view.poll();
    bool all = true;
    for (const auto& n : names) all = all && view.is_active(n, rt::monotonic_ns(), kHealthMaxAgeNs);
    if (all) return 0;
    std::this_thread::sleep_for(50ms);
  }
  std::string missing;
  for (const auto& n : names) {
    if (view.is_active(n, rt::monotonic_ns(), kHealthMaxAgeNs)) continue;
    if (!missing.empty()) missing += ", ";
    missing += n;
  }
  std::fprintf(stderr, "pendantctl: not active after %.1f s: %s\n", timeout_s, missing.c_str());
  return kExitNoAnswer;
}

nlohmann::json to_json(const StackView& view) {
  nlohmann::json j;
  for (const auto& [name, e] : view.services()) {
    nlohmann::json s;
    s["state"] = state_text(e.health);
    // When the counters were read (ns CLOCK_MONOTONIC of the service's host): services report at
    // a few Hz, so two services' counters differ by up to a report period (bench/soak aligns them).
    s["timestamp_ns"] = e.health.header.timestamp;
    // When pendantctl received it, on its own host's CLOCK_MONOTONIC: on a ground station the two
    // clocks are unrelated, so ages are taken from this one only (tools/pendantctl/README.md).
    s["received_ns"] = e.received_ns;
    s["loop_rate_hz"] = e.health.loop_rate_hz;
    s["loop_period_max_s"] = e.health.loop_period_max_s;
    s["last_error"] = std::string(text_of(e.health.last_error));
    nlohmann::json counters = nlohmann::json::object();
    for (std::uint32_t i = 0; i < e.health.counter_count && i < e.health.counters.size(); ++i) {
      counters[std::string(text_of(e.health.counters[i].name))] = e.health.counters[i].value;
    }
    s["counters"] = counters;
    j["services"][name] = s;
  }
  if (view.active_controller()) {
    j["active_controller"] = std::string(text_of(view.active_controller()->controller_name));
  }
  if (view.esc_telemetry()) j["esc"] = esc_json(*view.esc_telemetry());
  return j;
}

// Whether the view holds a report of each named service and the (latched) active controller.
bool complete(const StackView& view, const std::vector<std::string>& names) {
  if (!view.active_controller()) return false;
  return std::all_of(names.begin(), names.end(),
                     [&](const std::string& n) { return view.services().count(n) > 0; });
}

int cmd_snapshot(dds::Participant& p, const std::string& out, double listen_s,
                 const std::string& until) {
  StackView view(p);
  const auto listen = std::chrono::milliseconds(static_cast<int>(listen_s * 1000));
  if (until.empty()) {
    sleep_polling(view, listen);
  } else {
    // A fresh participant discovers each service in its own time (secured, after a handshake with
    // each), so a fixed listen is either too short for the slowest or long for every run.
    const auto names = split(until);
    const auto end = std::chrono::steady_clock::now() + listen;
    while (std::chrono::steady_clock::now() < end && !complete(view, names)) {
      view.poll();
      std::this_thread::sleep_for(20ms);
    }
    // Half a second more for the ESC telemetry (esc_output.telemetry_hz, 10 Hz by default), which
    // comes only where ESCs report and so is not waited for.
    sleep_polling(view, std::min(std::chrono::duration_cast<std::chrono::milliseconds>(
                                     end - std::chrono::steady_clock::now()),
                                 std::chrono::milliseconds(500)));
    if (!complete(view, names)) {
      std::fprintf(stderr, "pendantctl: snapshot after %.1f s without all of %s\n", listen_s,
                   until.c_str());
    }
  }
  std::ofstream f(out);
  if (!f) {
    std::fprintf(stderr, "pendantctl: cannot write %s\n", out.c_str());
    return 2;
  }
  f << to_json(view).dump(2) << "\n";
  return 0;
}

void print_table(const StackView& view) {
  const std::uint64_t now = rt::monotonic_ns();
  std::printf("%-14s %-18s %9s %10s  %s\n", "SERVICE", "STATE", "RATE Hz", "MAX dt ms",
              "COUNTERS / LAST ERROR");
  for (const auto& [name, e] : view.services()) {
    const bool stale = now - e.received_ns > kHealthMaxAgeNs;
    std::string counters;
    for (std::uint32_t i = 0; i < e.health.counter_count && i < e.health.counters.size(); ++i) {
      if (!counters.empty()) counters += " ";
      counters += std::string(text_of(e.health.counters[i].name)) + "=" +
                  std::to_string(e.health.counters[i].value);
    }
    const auto err = text_of(e.health.last_error);
    std::printf("%-14s %-18s %9.1f %10.2f  %s%s%s\n", name.c_str(),
                stale ? "silent" : state_text(e.health).c_str(), e.health.loop_rate_hz,
                e.health.loop_period_max_s * 1e3, counters.c_str(), err.empty() ? "" : "  | ",
                std::string(err).c_str());
  }
  if (view.services().empty()) std::printf("(no service is publishing health)\n");
  if (view.active_controller()) {
    std::printf("\nactive controller: %s\n",
                std::string(text_of(view.active_controller()->controller_name)).c_str());
  }
  if (view.thrusts()) {
    const auto& t = *view.thrusts();
    std::printf("thrusts N:");
    for (std::uint32_t i = 0; i < t.count && i < t.thrust.size(); ++i)
      std::printf(" %5.2f", t.thrust[i]);
    std::printf("%s\n", t.reachable ? "" : "  (wrench not reachable)");
  }
  if (view.esc_telemetry()) print_esc_table(*view.esc_telemetry(), now - view.esc_received_ns());
  if (!view.hop_latency().empty()) {
    // Age of the sensor sample when each stage published (the hop is the step between stages).
    std::printf("latency from the sensor sample (stage: mean / max us):");
    for (const auto& [stage, h] : view.hop_latency())
      std::printf("  %s %.0f / %.0f", stage.c_str() + 2, h.mean_us(), h.max_us);
    std::printf("\n");
  }
}

int cmd_status(dds::Participant& p, bool once, double interval_s) {
  StackView view(p);
  if (once) {
    // One table after listening long enough for discovery and one health report of every service
    // (they report at 2 Hz); --interval lengthens it on a slow host.
    sleep_polling(view, std::max(std::chrono::milliseconds(1500),
                                 std::chrono::milliseconds(static_cast<int>(interval_s * 1000))));
    print_table(view);
    return 0;
  }
  dds::StopOnSignal stop;
  while (!stop.requested()) {
    sleep_polling(view, std::chrono::milliseconds(static_cast<int>(interval_s * 1000)));
    std::printf("\033[H\033[2J");  // home + clear, like top
    print_table(view);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace
}  // namespace pendant::ctl

int main(int argc, char** argv) {
  using namespace pendant;
  CLI::App app{"pendantctl: talk to the running Pendant stack"};
  app.require_subcommand(1);
  app.fallthrough();                    // --dds/--timeout may also follow the subcommand
  dds::ParticipantOptions dds_options;  // add_cli_options reads the environment
  dds_options.name = "pendantctl";
  dds_options.security.identity = "operator";  // in secure mode (deploy/security/README.md)
  dds::add_cli_options(app, dds_options);
  double timeout_s = 5.0;
  app.add_option("--timeout", timeout_s, "seconds to wait for the stack to answer")
      ->capture_default_str();

  bool once = false;
  double interval_s = 0.5;
  auto* status = app.add_subcommand("status", "live status table");
  status->add_flag("--once", once, "print one table and exit");
  status->add_option("--interval", interval_s, "refresh period, s");

  std::string controller_name;
  auto* controller = app.add_subcommand("controller", "switch the active controller");
  controller->add_option("name", controller_name, "lqr | pdplus")->required();

  auto* arm = app.add_subcommand("arm", "arm the motors");
  auto* disarm = app.add_subcommand("disarm", "disarm the motors (zero thrust)");

  std::string wrench;
  double duration_s = 0.05;
  bool step = false;
  auto* disturb = app.add_subcommand("disturb", "inject a disturbance wrench into plant_sim");
  disturb->add_option("--wrench", wrench, "Fx,Fy,Fz,Mx,My,Mz in the body frame, N and N m")
      ->required();
  disturb->add_option("--duration", duration_s, "seconds")->capture_default_str();
  disturb->add_flag("--step", step, "a step (held for --duration) instead of an impulse");

  std::string ready;
  auto* wait = app.add_subcommand("wait", "wait until services report active");
  wait->add_option("--ready", ready, "comma-separated service names")->required();

  std::string out;
  double listen_s = 1.0;
  auto* snapshot =
      app.add_subcommand("snapshot", "write the newest health of every service as JSON");
  snapshot->add_option("--out", out, "JSON file")->required();
  snapshot->add_option("--listen", listen_s, "seconds to listen (with --until: at most)")
      ->capture_default_str();
  std::string until;
  snapshot->add_option("--until", until,
                       "comma-separated service names: write once each of them and the active "
                       "controller reported");

  auto* session = app.add_subcommand(
      "session",
      "read arm / disarm / controller NAME lines from stdin (one discovered participant)");

  double heartbeat_s = 0.0;
  auto* heartbeat = app.add_subcommand(
      "heartbeat", "send the operator heartbeat (the ground link esc_output may watch)");
  heartbeat->add_option("--duration", heartbeat_s, "seconds (0: until stopped)")
      ->capture_default_str();

  CLI11_PARSE(app, argc, argv);
  try {
    dds::Participant participant(dds_options);
    if (*status) return ctl::cmd_status(participant, once, interval_s);
    if (*controller) return ctl::cmd_controller(participant, controller_name, timeout_s);
    if (*arm) return ctl::cmd_arm(participant, true, timeout_s);
    if (*disarm) return ctl::cmd_arm(participant, false, timeout_s);
    if (*disturb) return ctl::cmd_disturb(participant, wrench, duration_s, step, timeout_s);
    if (*wait) return ctl::cmd_wait(participant, ready, timeout_s);
    if (*snapshot) return ctl::cmd_snapshot(participant, out, listen_s, until);
    if (*session) return ctl::cmd_session(participant, timeout_s);
    if (*heartbeat) return ctl::cmd_heartbeat(participant, heartbeat_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pendantctl: error: %s\n", e.what());
    return 2;
  }
  return 2;
}
