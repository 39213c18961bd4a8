// pendant_fault_injector: stands in for the controller (and the operator) in front of a real
// esc_output process and plays a scripted fault timeline on the wrench command topic, so a test can
// assert from the CAN frames what esc_output put on the bus.
//
//   pendant_fault_injector --out events.json [--rate 500] [--fx 3]
//
// Timeline (500 Hz commands of [Fx 0 0 0 0 0] on channel 0, source sample 1 ms before publishing):
//   arm                    operator arm (ArmCommand, request 1), then 1.0 s of good commands
//   stale_begin            the estimate freezes: commands keep coming for 0.8 s but carry the same
//                          source sample (seq and time), as an estimator that lost its sensors and
//                          keeps predicting would; its age passes 20 ms at stale_deadline
//   fresh_again            0.4 s of good commands: must stay zero (the 0.8 s fault latched
//   failsafe) rearm                  explicit arm (request 2), 0.6 s of good commands nan 50 ms of
//   commands with Fy = NaN, then 0.4 s of good commands (must stay zero) rearm2                 arm
//   (request 3), 0.6 s of good commands inf                    50 ms with Mz = +Inf, then 0.3 s of
//   good commands (stay zero) end                    disarm (request 4)
// Every event is written with its CLOCK_MONOTONIC and CLOCK_REALTIME time (ns) so the test can
// place it among candump's kernel timestamps (CLOCK_REALTIME).
//
//   pendant_fault_injector --steady --channel C --duration S
// A controller stand-in: good commands on channel C for S seconds. Source samples sit on a common
// 500 Hz grid of CLOCK_MONOTONIC (time and seq), so two of these processes answer the same samples,
// as a primary and a hot-standby controller fed by one estimator do.
//
//   pendant_fault_injector --arm-server
// A long-lived operator instead: reads "arm" / "disarm" lines on stdin, publishes an ArmCommand
// for each (new request id; the transient-local writer stays, so a restarted esc_output gets the
// last word) and answers "done <CLOCK_REALTIME ns>". One DDS discovery for a whole test instead of
// one per pendantctl call (seconds each in a loaded user-mode-linux guest).
#include <CLI/CLI.hpp>

#include <time.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "pendant/dds/dds.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/rt/clock.hpp"

namespace {

namespace msg = pendant::msg;
using namespace std::chrono_literals;

using pendant::rt::clock_ns;

struct Event {
  std::string name;
  std::uint64_t mono_ns;
  std::uint64_t real_ns;
};

class Injector {
 public:
  Injector(pendant::dds::Participant& p, double rate_hz, double fx)
      : wrench_(p.create_writer<msg::WrenchCommand>("command")),
        arm_(p.create_writer<msg::ArmCommand>("state")),
        period_ns_(static_cast<std::uint64_t>(1e9 / rate_hz)),
        fx_(fx) {}

  bool wait_matched(std::chrono::seconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (wrench_.status().matched_readers == 0 || arm_.status().matched_readers == 0) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(10ms);
    }
    std::this_thread::sleep_for(200ms);  // let the reliable handshake settle
    return true;
  }

  void mark(const std::string& name) {
    events_.push_back({name, clock_ns(CLOCK_MONOTONIC), clock_ns(CLOCK_REALTIME)});
  }

  void arm(bool on, const std::string& event) {
    msg::ArmCommand a{};
    a.header.timestamp_sample = clock_ns(CLOCK_MONOTONIC);
    a.header.timestamp = a.header.timestamp_sample;
    a.request_id = ++request_id_;
    a.arm = on;
    mark(event);
    arm_.write(a);
  }

  /// Publishes commands for `seconds`; `frozen` keeps the source sample of the last good one.
  void stream(double seconds, bool frozen) {
    // By the clock, not a count of periods: on a starved machine the phase keeps its length.
    const std::uint64_t end = clock_ns(CLOCK_MONOTONIC) + static_cast<std::uint64_t>(seconds * 1e9);
    while (clock_ns(CLOCK_MONOTONIC) < end) {
      publish(frozen, std::numeric_limits<double>::quiet_NaN(), -1);
      sleep_to_next();
    }
  }

  /// 50 ms of commands with `value` at index `axis` (a broken controller stays broken for a while;
  /// esc_output's reader keeps only the newest command, so a single one may be overtaken).
  void publish_bad(int axis, double value, const std::string& event) {
    mark(event);
    const std::uint64_t end = clock_ns(CLOCK_MONOTONIC) + 50'000'000;
    while (clock_ns(CLOCK_MONOTONIC) < end) {
      publish(false, value, axis);
      sleep_to_next();
    }
  }

  void record_source_deadline(const std::string& name, std::uint64_t age_ns) {
    // The frozen source sample's age passes age_ns at this monotonic time (real time by the same
    // offset as the stale_begin mark).
    const Event& begin = events_.back();
    const std::uint64_t mono = last_source_ns_ + age_ns;
    events_.push_back({name, mono, begin.real_ns + (mono - begin.mono_ns)});
  }

  bool write_json(const std::string& path) const {
    std::ofstream f(path);
    if (!f) return false;
    f << "{\n  \"events\": [\n";
    for (std::size_t i = 0; i < events_.size(); ++i) {
      f << "    {\"name\": \"" << events_[i].name << "\", \"mono_ns\": " << events_[i].mono_ns
        << ", \"real_ns\": " << events_[i].real_ns << "}" << (i + 1 < events_.size() ? "," : "")
        << "\n";
    }
    f << "  ],\n  \"commands\": " << commands_ << ",\n  \"late_periods\": " << late_periods_
      << "\n}\n";
    return static_cast<bool>(f);
  }

 private:
  void publish(bool frozen, double bad_value, int bad_axis) {
    const std::uint64_t now = clock_ns(CLOCK_MONOTONIC);
    msg::WrenchCommand c{};
    c.channel = 0;
    if (!frozen) {
      ++source_seq_;
      last_source_ns_ = now - 1'000'000;  // the estimate's sensor sample, 1 ms before
    }
    c.header.timestamp_sample = last_source_ns_;
    c.header.timestamp = now;
    c.header.seq = commands_;
    c.header.source_seq = source_seq_;
    c.header.source_timestamp_sample = last_source_ns_;
    c.wrench_b[0] = fx_;
    if (bad_axis >= 0) c.wrench_b[static_cast<std::size_t>(bad_axis)] = bad_value;
    c.actuated_axes = {true, true, false, false, false, true};
    c.controller = msg::ControllerKind::CONTROLLER_LQR;
    c.platform = msg::PlatformKind::PLATFORM_PT;
    wrench_.write(c);
    ++commands_;
  }

  void sleep_to_next() {
    const std::uint64_t now = clock_ns(CLOCK_MONOTONIC);
    if (next_ns_ == 0) next_ns_ = now;
    next_ns_ += period_ns_;
    if (next_ns_ < now) {  // late by more than a period: no burst to catch up, count it
      ++late_periods_;
      next_ns_ = now;
    }
    pendant::rt::sleep_until_ns(next_ns_);
  }

  pendant::dds::Writer<msg::WrenchCommand> wrench_;
  pendant::dds::Writer<msg::ArmCommand> arm_;
  std::uint64_t period_ns_;
  double fx_;
  std::uint64_t next_ns_ = 0;
  std::uint64_t source_seq_ = 0;
  std::uint64_t last_source_ns_ = 0;
  std::uint64_t commands_ = 0;
  std::uint64_t late_periods_ = 0;  ///< periods this process was scheduled too late to keep
  std::uint64_t request_id_ = 1000;
  std::vector<Event> events_;
};

}  // namespace

int main(int argc, char** argv) {
  pendant::dds::StopOnSignal stop;
  CLI::App app{"scripted faults on the wrench command topic in front of esc_output"};
  pendant::dds::ParticipantOptions opts;  // add_cli_options reads the environment
  opts.name = "injector";
  pendant::dds::add_cli_options(app, opts);
  std::string out;
  double rate_hz = 500.0;
  double fx = 3.0;
  bool arm_server = false;
  bool steady = false;
  std::uint32_t channel = 0;
  double duration_s = 5.0;
  app.add_option("--out", out, "events JSON");
  app.add_flag("--arm-server", arm_server, "arm/disarm lines on stdin -> ArmCommands");
  app.add_flag("--steady", steady, "good commands on --channel for --duration s");
  app.add_option("--channel", channel, "command channel (--steady)")->capture_default_str();
  app.add_option("--duration", duration_s, "s (--steady)")->capture_default_str();
  app.add_option("--rate", rate_hz, "command rate, Hz")->capture_default_str();
  app.add_option("--fx", fx, "commanded Fx, N (reachable for pt and ma)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  pendant::dds::Participant participant(opts);
  if (arm_server) {
    auto writer = participant.create_writer<msg::ArmCommand>("state");
    std::uint64_t id = clock_ns(CLOCK_REALTIME);  // unique across restarts of this server
    std::string line;
    while (std::getline(std::cin, line)) {
      if (line != "arm" && line != "disarm") continue;
      const auto end = std::chrono::steady_clock::now() + 30s;
      while (writer.status().matched_readers == 0 && std::chrono::steady_clock::now() < end)
        std::this_thread::sleep_for(5ms);
      msg::ArmCommand a{};
      a.header.timestamp_sample = clock_ns(CLOCK_MONOTONIC);
      a.header.timestamp = a.header.timestamp_sample;
      a.request_id = ++id;
      a.arm = line == "arm";
      const std::uint64_t t = clock_ns(CLOCK_REALTIME);
      const bool ok = writer.write(a);
      std::cout << (ok ? "done " : "failed ") << t << std::endl;
    }
    return 0;
  }
  if (steady) {
    auto writer = participant.create_writer<msg::WrenchCommand>("command");
    const auto match_end = std::chrono::steady_clock::now() + 30s;
    while (writer.status().matched_readers == 0 && std::chrono::steady_clock::now() < match_end)
      std::this_thread::sleep_for(5ms);
    constexpr std::uint64_t kPeriod = 2'000'000;
    const std::uint64_t end =
        clock_ns(CLOCK_MONOTONIC) + static_cast<std::uint64_t>(duration_s * 1e9);
    std::uint64_t last_grid = 0, seq = 0;
    while (!stop.requested() && clock_ns(CLOCK_MONOTONIC) < end) {
      const std::uint64_t now = clock_ns(CLOCK_MONOTONIC);
      const std::uint64_t grid = (now - 1'000'000) / kPeriod * kPeriod;  // the sample answered
      if (grid != last_grid) {
        last_grid = grid;
        msg::WrenchCommand c{};
        c.channel = channel;
        c.header.timestamp_sample = grid;
        c.header.timestamp = now;
        c.header.seq = seq++;
        c.header.source_seq = grid / kPeriod;
        c.header.source_timestamp_sample = grid;
        c.wrench_b[0] = fx;
        c.actuated_axes = {true, true, false, false, false, true};
        c.controller = msg::ControllerKind::CONTROLLER_LQR;
        c.platform = msg::PlatformKind::PLATFORM_PT;
        c.controller_instance = channel;
        writer.write(c);
      }
      // Wake at the next grid point + 1 ms (500 wake-ups per second, not a spin: the guest has one
      // CPU).
      const std::uint64_t wake = grid + kPeriod + 1'000'000 + 50'000;
      pendant::rt::sleep_until_ns(wake);
    }
    return 0;
  }
  if (out.empty()) {
    std::fprintf(stderr, "fault_injector: --out is required\n");
    return 2;
  }
  Injector inj(participant, rate_hz, fx);
  if (!inj.wait_matched(20s)) {
    std::fprintf(stderr, "fault_injector: esc_output did not match within 20 s\n");
    return 4;
  }
  constexpr std::uint64_t kSourceAgeLimitNs = 20'000'000;  // esc_output.max_source_age_ms
  inj.arm(true, "arm");
  inj.stream(1.0, false);
  inj.mark("stale_begin");
  inj.record_source_deadline("stale_deadline", kSourceAgeLimitNs);
  inj.stream(0.8, true);
  inj.mark("fresh_again");
  inj.stream(0.4, false);
  inj.arm(true, "rearm");
  inj.stream(0.6, false);
  inj.publish_bad(1, std::numeric_limits<double>::quiet_NaN(), "nan");
  inj.stream(0.4, false);
  inj.arm(true, "rearm2");
  inj.stream(0.6, false);
  inj.publish_bad(5, std::numeric_limits<double>::infinity(), "inf");
  inj.stream(0.3, false);
  inj.arm(false, "end");
  std::this_thread::sleep_for(300ms);
  if (!inj.write_json(out)) {
    std::fprintf(stderr, "fault_injector: cannot write %s\n", out.c_str());
    return 2;
  }
  return 0;
}
