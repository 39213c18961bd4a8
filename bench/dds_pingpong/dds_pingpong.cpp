// pendant_dds_pingpong: one-hop DDS round trip through pendant::dds (benchmark, never a test).
//   pendant_dds_pingpong pong --dds V --domain N           echoes every ping until SIGTERM
//   pendant_dds_pingpong ping --dds V --domain N --rate 500 --count 5000 --json out.json
// The ping side writes a LatencyTrace (about 270 bytes in CDR) at --rate on "pendant/bench/ping",
// the pong side writes it back on "pendant/bench/pong"; both wait in a WaitSet (like the services
// will). The ping side prints median, p99 and max round trip and writes them as JSON.
#include <sys/utsname.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "pendant/dds/dds.hpp"
#include "pendant/metrics/percentile.hpp"
#include "pendant/msg/diagnostics.hpp"
#include "pendant/rt/clock.hpp"

namespace {

using namespace std::chrono_literals;
namespace dds = pendant::dds;
namespace msg = pendant::msg;
constexpr std::string_view kPing = "pendant/bench/ping";
constexpr std::string_view kPong = "pendant/bench/pong";

int pong(const dds::ParticipantOptions& o, dds::StopOnSignal& stop) {
  dds::Participant p(o);
  auto r = p.create_reader<msg::LatencyTrace>("stream", kPing);
  auto w = p.create_writer<msg::LatencyTrace>("stream", {}, kPong);
  dds::WaitSet ws(p);
  ws.attach(r);
  stop.attach(ws);
  msg::LatencyTrace s{};
  while (ws.wait(1s) != dds::WaitResult::kStopped) {
    while (r.take(s)) w.write(s);
  }
  return 0;
}

double percentile(const std::vector<double>& v, double q) {  // q in [0, 1]; 0 when empty
  return v.empty() ? 0.0 : pendant::metrics::percentile(v, q * 100.0);
}

int ping(const dds::ParticipantOptions& o, dds::StopOnSignal& stop, double rate, std::size_t count,
         std::size_t warmup, const std::string& label, const std::string& json_path) {
  dds::Participant p(o);
  auto w = p.create_writer<msg::LatencyTrace>("stream", {}, kPing);
  auto r = p.create_reader<msg::LatencyTrace>("stream", kPong);
  dds::WaitSet ws(p);
  ws.attach(r);
  stop.attach(ws);
  const auto t_end = std::chrono::steady_clock::now() + 20s;
  while ((w.status().matched_readers == 0 || r.status().matched_writers == 0) &&
         std::chrono::steady_clock::now() < t_end) {
    std::this_thread::sleep_for(10ms);
  }
  if (w.status().matched_readers == 0) {
    std::fprintf(stderr, "ping: no pong matched within 20 s\n");
    return 1;
  }
  std::this_thread::sleep_for(200ms);  // both sides fully matched
  std::vector<double> rtt_us;
  rtt_us.reserve(count);
  std::size_t lost = 0;
  msg::LatencyTrace s{};
  msg::LatencyTrace back{};
  s.hop_count = 8;
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate));
  auto next = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < count + warmup && !stop.requested(); ++i) {
    s.header.seq = i;
    s.header.timestamp = pendant::rt::monotonic_ns();
    w.write(s);
    bool got = false;
    const auto give_up = std::chrono::steady_clock::now() + 200ms;
    while (!got && std::chrono::steady_clock::now() < give_up) {
      if (ws.wait(100ms) != dds::WaitResult::kData) continue;
      while (r.take(back)) {
        if (back.header.seq == i) got = true;  // older replies (after a loss) are ignored
      }
    }
    const double us = static_cast<double>(pendant::rt::monotonic_ns() - s.header.timestamp) / 1e3;
    if (i >= warmup) {
      if (got) {
        rtt_us.push_back(us);
      } else {
        ++lost;
      }
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
  const double med = percentile(rtt_us, 0.5);
  const double p99 = percentile(rtt_us, 0.99);
  const double mx = rtt_us.empty() ? 0.0 : *std::max_element(rtt_us.begin(), rtt_us.end());
  utsname u{};
  uname(&u);
  std::printf(
      "%-6s pendant::dds round trip over %zu samples at %.0f Hz: median %.1f us, p99 %.1f us, "
      "max %.1f us, lost %zu (%s, %u cores)\n",
      label.c_str(), rtt_us.size(), rate, med, p99, mx, lost, u.nodename,
      std::thread::hardware_concurrency());
  if (!json_path.empty()) {
    nlohmann::json j = {{"label", label},
                        {"ping_vendor", dds::to_string(o.vendor)},
                        {"rate_hz", rate},
                        {"samples", rtt_us.size()},
                        {"lost", lost},
                        {"message", "pendant::wire::LatencyTrace"},
                        {"message_bytes_neutral", sizeof(msg::LatencyTrace)},
                        {"qos_profile", "stream"},
                        {"rtt_us", {{"median", med}, {"p99", p99}, {"max", mx}}},
                        {"machine",
                         {{"host", u.nodename},
                          {"kernel", u.release},
                          {"cores", std::thread::hardware_concurrency()}}}};
    std::ofstream(json_path) << j.dump(2) << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  dds::StopOnSignal stop;
  CLI::App app{"One-hop DDS ping-pong through pendant::dds (a benchmark: it never fails on speed)"};
  app.require_subcommand(1);
  dds::ParticipantOptions opts;
  opts.name = "pendant_dds_pingpong";
  double rate = 500.0;
  std::size_t count = 5000;
  std::size_t warmup = 100;
  std::string label = "run";
  std::string json;
  auto* pi = app.add_subcommand("ping", "send pings, measure round trips");
  auto* po = app.add_subcommand("pong", "echo pings until SIGTERM");
  for (auto* sc : {pi, po}) dds::add_cli_options(*sc, opts);
  pi->add_option("--rate", rate, "pings per second")->capture_default_str();
  pi->add_option("--count", count, "measured pings")->capture_default_str();
  pi->add_option("--warmup", warmup, "unmeasured pings first")->capture_default_str();
  pi->add_option("--label", label, "name of this pairing in the output, e.g. C-F");
  pi->add_option("--json", json, "write the figures here");
  CLI11_PARSE(app, argc, argv);
  try {
    if (pi->parsed()) return ping(opts, stop, rate, count, warmup, label, json);
    return pong(opts, stop);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pendant_dds_pingpong: %s\n", e.what());
    return 2;
  }
}
