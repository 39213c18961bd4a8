// pendant_sensor_injector: stands in for the flight controller in front of real imu_ingest and
// estimator processes and plays a scripted timeline of bad sensor input, while it watches the
// estimate topic (every estimate must be finite) and the health topic (what the services say).
//
//   pendant_sensor_injector --out result.json
//
// The platform hangs still: attitude identity (FRD = NED up to the hanging pose), zero rates and
// velocity. Attitude at 500 Hz and velocity at 100 Hz, with sample times 1 ms before publishing.
// Timeline:
//   good       1.0 s of good samples (the estimator initialises and runs)
//   bad        2.0 s in which every 10th attitude slot carries one bad sample in turn (NaN in the
//              quaternion, +Inf rate, 100 rad/s rate, |q| = 1.5, a duplicate of the last sample,
//              a sample 5 ms older than the last) and every 5th velocity slot one (NaN, 50 m/s,
//              duplicate, time backwards), each bad sample sent besides the good one of its slot
//   velocity_stopped  1.0 s of attitude only: imu_ingest says velocity unavailable, the estimator
//              says velocity missing
//   all_stopped       1.0 s of nothing: the estimator says no measurement
//   resumed    3.0 s of good samples: both healthy again (the estimator restarts its filter after
//              the gap, and a loaded host may delay a health report by a period)
// Health texts are recorded at the end of each phase. Exit 0 when it ran (the test judges).
#include <CLI/CLI.hpp>

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "pendant/dds/dds.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/rt/clock.hpp"

namespace {

namespace msg = pendant::msg;
using namespace std::chrono_literals;

using pendant::rt::monotonic_ns;

template <std::size_t N>
std::string text(const std::array<char, N>& a) {
  std::size_t n = 0;
  while (n < N && a[n] != '\0') ++n;
  return {a.data(), n};
}

class Injector {
 public:
  explicit Injector(pendant::dds::Participant& p)
      : attitude_(p.create_writer<msg::Attitude>("sensor")),
        velocity_(p.create_writer<msg::Velocity>("sensor")),
        estimate_(p.create_reader<msg::JointStateEstimate>("stream")),
        health_(p.create_reader<msg::ServiceHealth>("diagnostics")) {}

  bool wait_matched(std::chrono::seconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (attitude_.status().matched_readers == 0 || velocity_.status().matched_readers == 0) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(10ms);
    }
    std::this_thread::sleep_for(300ms);
    return true;
  }

  /// Runs one phase: `att`/`vel` publish good samples; `bad` injects the bad ones.
  void phase(const std::string& name, double seconds, bool att, bool vel, bool bad) {
    const std::uint64_t end = monotonic_ns() + static_cast<std::uint64_t>(seconds * 1e9);
    std::uint64_t next = monotonic_ns();
    while (monotonic_ns() < end) {
      const std::uint64_t now = monotonic_ns();
      ++slot_;
      if (att) send_attitude(now, bad && slot_ % 10 == 0);
      if (vel && slot_ % 5 == 0) send_velocity(now, bad && slot_ % 25 == 0);
      poll();
      next += 2'000'000;  // 500 Hz
      if (next < monotonic_ns()) next = monotonic_ns();
      pendant::rt::sleep_until_ns(next);
    }
    // The health reports that arrived up to here describe this phase: it lasts >= 1 s and they
    // come at 4 Hz, so the newest is at most ~250 ms old (publishing continued meanwhile).
    nlohmann::json p;
    p["name"] = name;
    for (const auto& [svc, h] : last_health_) {
      p["health"][svc] = {{"degraded", h.first}, {"last_error", h.second}};
    }
    p["estimates_so_far"] = estimates_;
    phases_.push_back(p);
  }

  nlohmann::json result() const {
    nlohmann::json j;
    j["phases"] = phases_;
    j["estimates"] = estimates_;
    j["non_finite_estimates"] = non_finite_estimates_;
    j["bad_sent"] = bad_sent_;
    j["counters"] = counters_;
    return j;
  }

 private:
  void send_attitude(std::uint64_t now, bool bad) {
    msg::Attitude a{};
    a.header.timestamp_sample = now - 1'000'000;
    a.header.timestamp = now;
    a.header.seq = ++att_seq_;
    a.quaternion_ned_frd = {1.0, 0.0, 0.0, 0.0};
    attitude_.write(a);
    last_att_ = a;
    if (!bad) return;
    msg::Attitude b = a;
    b.header.seq = ++att_seq_;
    b.header.timestamp_sample = now - 500'000;  // newer than the good one, so order is not why
    const double nan = std::numeric_limits<double>::quiet_NaN();
    switch (att_bad_++ % 6) {
      case 0:
        b.quaternion_ned_frd[2] = nan;
        ++bad_sent_["attitude_non_finite"];
        break;
      case 1:
        b.angular_rate_frd[0] = std::numeric_limits<double>::infinity();
        ++bad_sent_["attitude_non_finite"];
        break;
      case 2:
        b.angular_rate_frd[2] = 100.0;  // above max_rate_radps (35)
        ++bad_sent_["attitude_out_of_range"];
        break;
      case 3:
        b.quaternion_ned_frd = {1.5, 0.0, 0.0, 0.0};
        ++bad_sent_["attitude_not_unit"];
        break;
      case 4:
        b = a;  // the same sample again (same seq and time)
        ++bad_sent_["attitude_duplicate"];
        break;
      case 5:
        b.header.timestamp_sample = a.header.timestamp_sample - 5'000'000;
        ++bad_sent_["attitude_backwards"];
        break;
    }
    attitude_.write(b);
  }

  void send_velocity(std::uint64_t now, bool bad) {
    msg::Velocity v{};
    v.header.timestamp_sample = now - 1'000'000;
    v.header.timestamp = now;
    v.header.seq = ++vel_seq_;
    velocity_.write(v);
    if (!bad) return;
    msg::Velocity b = v;
    b.header.seq = ++vel_seq_;
    b.header.timestamp_sample = now - 500'000;
    switch (vel_bad_++ % 4) {
      case 0:
        b.velocity_ned[1] = std::numeric_limits<double>::quiet_NaN();
        ++bad_sent_["velocity_non_finite"];
        break;
      case 1:
        b.velocity_ned[0] = 50.0;  // above max_speed_mps (20)
        ++bad_sent_["velocity_out_of_range"];
        break;
      case 2:
        b = v;
        ++bad_sent_["velocity_duplicate"];
        break;
      case 3:
        b.header.timestamp_sample = v.header.timestamp_sample - 20'000'000;
        ++bad_sent_["velocity_backwards"];
        break;
    }
    velocity_.write(b);
  }

  void poll() {
    msg::JointStateEstimate e;
    while (estimate_.take(e)) {
      ++estimates_;
      bool finite = true;
      for (double x : e.q) finite = finite && std::isfinite(x);
      for (double x : e.qdot) finite = finite && std::isfinite(x);
      for (double x : e.covariance) finite = finite && std::isfinite(x);
      if (!finite) ++non_finite_estimates_;
    }
    msg::ServiceHealth h;
    while (health_.take(h)) {
      const std::string name = text(h.service_name);
      last_health_[name] = {h.degraded, text(h.last_error)};
      for (std::uint32_t i = 0; i < h.counter_count && i < h.counters.size(); ++i) {
        counters_[name][text(h.counters[i].name)] = h.counters[i].value;
      }
    }
  }

  pendant::dds::Writer<msg::Attitude> attitude_;
  pendant::dds::Writer<msg::Velocity> velocity_;
  pendant::dds::Reader<msg::JointStateEstimate> estimate_;
  pendant::dds::Reader<msg::ServiceHealth> health_;
  std::uint64_t slot_ = 0, att_seq_ = 0, vel_seq_ = 0, att_bad_ = 0, vel_bad_ = 0;
  msg::Attitude last_att_{};
  std::uint64_t estimates_ = 0, non_finite_estimates_ = 0;
  std::map<std::string, std::uint64_t> bad_sent_;
  std::map<std::string, std::pair<bool, std::string>> last_health_;
  std::map<std::string, std::map<std::string, std::uint64_t>> counters_;
  nlohmann::json phases_ = nlohmann::json::array();
};

}  // namespace

int main(int argc, char** argv) {
  pendant::dds::StopOnSignal stop;
  CLI::App app{"scripted bad sensor input in front of imu_ingest and the estimator"};
  pendant::dds::ParticipantOptions opts;  // add_cli_options reads the environment
  opts.name = "sensors";
  pendant::dds::add_cli_options(app, opts);
  std::string out;
  app.add_option("--out", out, "result JSON")->required();
  CLI11_PARSE(app, argc, argv);
  pendant::dds::Participant participant(opts);
  Injector inj(participant);
  if (!inj.wait_matched(20s)) {
    std::fprintf(stderr, "sensor_injector: imu_ingest did not match within 20 s\n");
    return 4;
  }
  inj.phase("good", 1.0, true, true, false);
  inj.phase("bad", 2.0, true, true, true);
  inj.phase("velocity_stopped", 1.0, true, false, false);
  inj.phase("all_stopped", 1.0, false, false, false);
  inj.phase("resumed", 3.0, true, true, false);
  std::ofstream(out) << inj.result().dump(2) << "\n";
  return 0;
}
