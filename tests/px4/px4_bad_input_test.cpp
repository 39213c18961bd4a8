// Bad PX4 input over DDS: plays the Micro XRCE-DDS Agent (a Fast DDS participant publishing PX4's
// vehicle_attitude, vehicle_angular_velocity and vehicle_odometry, px4_out QoS) against a real
// `imu_ingest --fc px4` process, injects faults into an otherwise good 500 Hz stream and reads
// imu_ingest's own health report (its counters) after it stops:
//   a NaN quaternion, a non-unit quaternion (|q| = 0.9)      -> non_finite 1, not_unit_quat 1
//   a 50 ms gap, then a sample taken 30 ms before it is sent -> stale >= 1
//   the same sample sent twice                              -> duplicate >= 1
//   PX4's microsecond clock stepping back 0.5 s, later forward 1 s
//                                                           -> px4_clock_jumps 2, the samples
//                                                              mapped across each step refused
//                                                              (time_backwards, from_future)
//   quat_reset_counter and the odometry's reset_counter changing once each -> px4_resets 2
// and nothing else refused (the refusals across a clock step are bounded by the jump confirmation),
// every accepted sample published. Samples best effort loses before imu_ingest sees them (a
// 10-deep reader on a loaded machine) are printed as a figure, not judged. Exit 0 pass,
// 1 fail, 77 skip (imu_ingest never matched: no DDS here).
//   px4_bad_input_test --imu-ingest PATH --config FILE
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "pendant/dds/dds.hpp"
#include "pendant/dds/px4_topic.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/msg/px4_msgs.hpp"
#include "pendant/service/health_reporter.hpp"

extern char** environ;

namespace {

using namespace pendant;
using dds::Px4Direction;

std::uint64_t realtime_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000ULL;
}

int failures = 0;
void check(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "PASS" : "FAIL", what.c_str());
  if (!ok) ++failures;
}

}  // namespace

int main(int argc, char** argv) {
  std::string imu_ingest;
  std::string config;
  CLI::App app{"bad PX4 input against imu_ingest --fc px4"};
  app.add_option("--imu-ingest", imu_ingest)->required();
  app.add_option("--config", config)->required();
  CLI11_PARSE(app, argc, argv);

  // imu_ingest on Cyclone DDS (the stack's default), we on Fast DDS (the agent's vendor).
  setenv("PENDANT_DDS", "cyclonedds", 1);
  std::vector<std::string> args = {imu_ingest, "--fc", "px4", "--config", config};
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  pid_t child = 0;
  if (posix_spawn(&child, imu_ingest.c_str(), nullptr, nullptr, cargs.data(), environ) != 0) {
    std::printf("FAIL cannot start %s\n", imu_ingest.c_str());
    return 1;
  }

  dds::ParticipantOptions o = dds::ParticipantOptions::from_env("px4_agent");
  o.vendor = dds::Vendor::kFastDds;
  dds::Participant p(o);
  const dds::Px4TopicOptions t;
  auto att = p.create_writer<msg::px4::VehicleAttitude>(
      "px4_out", {}, dds::px4_topic(t, Px4Direction::kOut, "vehicle_attitude"));
  auto rate = p.create_writer<msg::px4::VehicleAngularVelocity>(
      "px4_out", {}, dds::px4_topic(t, Px4Direction::kOut, "vehicle_angular_velocity"));
  auto odo = p.create_writer<msg::px4::VehicleOdometry>(
      "px4_out", {}, dds::px4_topic(t, Px4Direction::kOut, "vehicle_odometry"));
  auto health = p.create_reader<msg::ServiceHealth>("diagnostics");
  auto meas = p.create_reader<msg::Measurement>("stream");

  const auto t0 = std::chrono::steady_clock::now();
  while (att.status().matched_readers < 1 || odo.status().matched_readers < 1 ||
         meas.status().matched_writers < 1) {
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(30)) {
      std::printf("SKIP imu_ingest did not match within 30 s\n");
      kill(child, SIGTERM);
      waitpid(child, nullptr, 0);
      return 77;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // both sides' discovery settles

  // The stream: 500 Hz attitude + rate, 100 Hz odometry; PX4's clock = system time + 2 s + step.
  std::int64_t step_us = 2'000'000;
  std::uint8_t quat_reset = 0;
  std::uint8_t odom_reset = 0;
  std::uint64_t good_attitude = 0;
  std::uint64_t measurements = 0;
  msg::px4::VehicleAttitude last{};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto next = std::chrono::steady_clock::now();
  constexpr int kTicks = 2000;  // 4 s
  for (int i = 0; i < kTicks; ++i) {
    next += std::chrono::milliseconds(2);
    std::this_thread::sleep_until(next);
    if (i == 900) step_us -= 500'000;     // PX4's clock back 0.5 s
    if (i == 1400) step_us += 1'000'000;  // and forward 1 s
    if (i == 600) quat_reset = 1;
    if (i == 700) odom_reset = 1;
    const std::uint64_t now =
        static_cast<std::uint64_t>(static_cast<std::int64_t>(realtime_us()) + step_us);
    msg::px4::VehicleAngularVelocity r{};
    r.timestamp_sample = now - 100;
    r.timestamp = now;
    r.xyz = {0.01F, -0.02F, 0.03F};
    rate.write(r);
    msg::px4::VehicleAttitude a{};
    a.timestamp_sample = now - 200;
    a.timestamp = now;
    a.q = {1.0F, 0.0F, 0.0F, 0.0F};
    a.quat_reset_counter = quat_reset;
    bool bad = true;
    if (i == 300) {
      a.q[0] = nan;
    } else if (i == 400) {
      a.q = {0.9F, 0.0F, 0.0F, 0.0F};
    } else if (i >= 500 && i < 525) {
      continue;  // 50 ms without attitude (the rate goes on) ...
    } else if (i == 525) {
      a.timestamp_sample = now - 30'000;  // ... then a sample taken 30 ms ago: stale
    } else if (i == 800) {
      a = last;  // the previous sample again
    } else {
      bad = false;
    }
    att.write(a);
    if (!bad) {
      last = a;
      ++good_attitude;
    }
    if (i % 5 == 0) {
      msg::px4::VehicleOdometry v{};
      v.timestamp_sample = now - 300;
      v.timestamp = now;
      v.pose_frame = 1;
      v.q = {1.0F, 0.0F, 0.0F, 0.0F};
      v.velocity_frame = 1;
      v.velocity = {0.1F, 0.0F, 0.0F};
      v.reset_counter = odom_reset;
      odo.write(v);
    }
    msg::Measurement m;
    while (meas.take(m)) measurements += m.orientation_available ? 1 : 0;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  msg::Measurement m;
  while (meas.take(m)) measurements += m.orientation_available ? 1 : 0;
  kill(child, SIGTERM);  // imu_ingest publishes a final health report
  int status = 0;
  waitpid(child, &status, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  std::map<std::string, std::uint64_t> counters;
  msg::ServiceHealth h;
  while (health.take(h)) {
    if (service::text_of(h.service_name) != "imu_ingest") continue;
    counters.clear();
    for (std::uint32_t k = 0; k < h.counter_count && k < h.counters.size(); ++k)
      counters[std::string(service::text_of(h.counters[k].name))] = h.counters[k].value;
  }
  std::printf("imu_ingest exit %d; counters:", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  for (const auto& [k, v] : counters)
    std::printf(" %s=%llu", k.c_str(), static_cast<unsigned long long>(v));
  std::printf("\n");
  auto c = [&](const char* name) { return counters.count(name) ? counters[name] : ~0ULL; };
  check(!counters.empty(), "imu_ingest's health report received");
  check(c("non_finite") == 1, "NaN quaternion refused (non_finite 1)");
  check(c("not_unit_quat") == 1, "non-unit quaternion refused (not_unit_quat 1)");
  check(c("stale") >= 1 && c("stale") != ~0ULL,
        "sample 30 ms old after a gap refused (stale >= 1; a stall of imu_ingest adds more)");
  check(c("duplicate") == 1, "repeated sample refused (duplicate 1)");
  check(c("px4_clock_jumps") == 2, "clock back 0.5 s and forward 1 s: px4_clock_jumps 2");
  check(c("time_backwards") >= 1 && c("time_backwards") != ~0ULL,
        "samples mapped across the step back refused (time_backwards >= 1)");
  check(c("from_future") >= 1 && c("from_future") != ~0ULL,
        "samples mapped across the step forward refused (from_future >= 1)");
  check(c("px4_resets") == 2,
        "quat_reset_counter and reset_counter changes counted (px4_resets 2)");
  // Refused across a clock step: the samples of all three topics between the step and its
  // confirmation (jump_confirm 5 candidates), at most 5 per step.
  check(c("time_backwards") + c("from_future") <= 10,
        "no more refused across the steps than the jump confirmation takes (" +
            std::to_string(c("time_backwards") + c("from_future")) + " <= 10)");
  check(c("duplicate") == 1 && c("out_of_range") == 0, "no other sample refused");
  check(c("published") == c("attitude_ok") + c("velocity_ok"),
        "every accepted sample published (published " + std::to_string(c("published")) + ")");
  std::printf(
      "figure: %llu of %llu good attitude samples accepted (the rest lost in best-effort "
      "delivery before imu_ingest took them); %llu Measurements with orientation received; "
      "load average %.1f\n",
      static_cast<unsigned long long>(c("attitude_ok")),
      static_cast<unsigned long long>(good_attitude), static_cast<unsigned long long>(measurements),
      [] {
        double l[1] = {0};
        return getloadavg(l, 1) == 1 ? l[0] : 0.0;
      }());
  return failures == 0 ? 0 : 1;
}
