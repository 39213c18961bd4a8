// pendant_esc_host: runs N simulated ESC nodes (pendant::esc_sim) on a SocketCAN interface, for
// the CAN tests. ESC i has node id first_node + i and ESC index i. At exit (duration elapsed or
// SIGTERM/SIGINT) it prints a JSON summary per node on stdout.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <csignal>
#include <ctime>
#include <iostream>
#include <vector>

#include "pendant/esc_sim/esc_node.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/socketcan/socketcan.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

using pendant::rt::monotonic_ns;

struct SocketSink final : pendant::esc_sim::FrameSink {
  explicit SocketSink(pendant::socketcan::SocketCan& c) : can(c) {}
  void send(const pendant::dronecan::CanFrame& f) noexcept override { can.send(f); }
  pendant::socketcan::SocketCan& can;
};

const char* state_name(pendant::esc_sim::EscState s) {
  switch (s) {
    case pendant::esc_sim::EscState::kIdle:
      return "idle";
    case pendant::esc_sim::EscState::kRunning:
      return "running";
    case pendant::esc_sim::EscState::kWatchdog:
      return "watchdog";
  }
  return "?";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simulated DroneCAN ESC nodes on a SocketCAN interface"};
  std::string iface = "vcan0";
  int nodes = 4;
  int first_node = 20;
  double duration_s = 5.0;
  pendant::esc_sim::EscConfig base;
  app.add_option("--interface", iface, "CAN interface");
  app.add_option("--nodes", nodes, "number of ESCs (1..20)")->check(CLI::Range(1, 20));
  app.add_option("--first-node", first_node, "node id of ESC 0")->check(CLI::Range(1, 107));
  app.add_option("--duration", duration_s, "run time, s");
  app.add_option("--watchdog-timeout", base.watchdog_timeout_s, "s");
  app.add_option("--status-rate", base.status_rate_hz, "Hz");
  app.add_option("--time-constant", base.motor.time_constant_s, "motor lag, s");
  CLI11_PARSE(app, argc, argv);

  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  try {
    std::vector<pendant::esc_sim::EscNode> escs;
    for (int i = 0; i < nodes; ++i) {
      pendant::esc_sim::EscConfig c = base;
      c.node_id = static_cast<std::uint8_t>(first_node + i);
      c.esc_index = static_cast<std::uint8_t>(i);
      escs.emplace_back(c);
    }
    pendant::socketcan::SocketCan can = pendant::socketcan::SocketCan::open(iface);
    SocketSink sink(can);
    const std::uint64_t start = monotonic_ns();
    const auto end = start + static_cast<std::uint64_t>(duration_s * 1e9);
    pendant::socketcan::RxFrame rx;
    std::uint64_t now = start;
    while (!g_stop && now < end) {
      const bool got = can.receive(rx, 1);
      now = monotonic_ns();
      if (got) {
        for (auto& e : escs) e.on_frame(rx.frame, now);
      }
      for (auto& e : escs) e.poll(now, sink);
    }
    nlohmann::json out;
    out["interface"] = iface;
    out["tx_frames"] = can.counters().tx_frames;
    out["tx_dropped"] = can.counters().tx_dropped;
    for (const auto& e : escs) {
      out["escs"].push_back({{"node_id", e.config().node_id},
                             {"esc_index", e.config().esc_index},
                             {"state", state_name(e.state())},
                             {"thrust_n", e.thrust_n()},
                             {"last_command", e.last_command()},
                             {"commands", e.commands_received()},
                             {"watchdog_trips", e.watchdog_trips()},
                             {"malformed", e.decoder_counters().malformed()}});
    }
    std::cout << out.dump() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "pendant_esc_host: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
