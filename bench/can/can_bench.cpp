// DroneCAN/SocketCAN benchmark (not a test): prints figures and writes JSON.
//  1. encode cost per RawCommand (serialise + frame) for 4, 6 and 8 ESCs, and decode cost;
//  2. vcan send -> receive latency at 500 Hz: one socket sends a 4-ESC command every 2 ms
//     (absolute-time pacing), another socket in a second thread receives it. Reported: user
//     space to user space (CLOCK_MONOTONIC before send() -> after recvmsg()) and send -> kernel
//     receive timestamp (SO_TIMESTAMPNS). Mode (native-vcan / uml-vcan) from PENDANT_CAN_MODE,
//     which launch/with-bus exports: UML figures are not those of a real kernel.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "pendant/bench/report.hpp"
#include "pendant/dronecan/codec.hpp"
#include "pendant/dronecan/decoder.hpp"
#include "pendant/metrics/percentile.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/socketcan/socketcan.hpp"

namespace dc = pendant::dronecan;
namespace sc = pendant::socketcan;

namespace {

using pendant::rt::monotonic_ns;

struct Summary {
  double median, p99, max, min, mean;
  std::size_t n;
};
Summary summarize(std::vector<double> v) {
  Summary s{};
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = pendant::metrics::percentile_sorted(v, 50);
  s.p99 = pendant::metrics::percentile_sorted(v, 99);
  s.max = v.back();
  s.min = v.front();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}
nlohmann::json to_json(const Summary& s, const char* unit) {
  return {{"unit", unit}, {"n", s.n},     {"median", s.median}, {"p99", s.p99},
          {"max", s.max}, {"min", s.min}, {"mean", s.mean}};
}

volatile std::uint8_t g_sink;

// Median over `batches` of the mean ns per call over `reps` calls.
template <typename F>
Summary time_per_call(F&& f, int batches, int reps) {
  std::vector<double> per_call;
  for (int b = 0; b < batches; ++b) {
    const std::uint64_t t0 = monotonic_ns();
    for (int i = 0; i < reps; ++i) f(i);
    per_call.push_back(static_cast<double>(monotonic_ns() - t0) / reps);
  }
  return summarize(per_call);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DroneCAN encode cost and vcan latency benchmark"};
  std::string iface = "vcan0", out_path = "can_bench.json";
  double seconds = 10.0, rate_hz = 500.0;
  bool no_bus = false;
  app.add_option("--interface", iface);
  app.add_option("--seconds", seconds, "latency run length");
  app.add_option("--rate", rate_hz, "command rate, Hz");
  app.add_option("--out", out_path, "JSON output file");
  app.add_flag("--no-bus", no_bus, "encode/decode figures only");
  CLI11_PARSE(app, argc, argv);

  nlohmann::json j;
  const char* mode = std::getenv("PENDANT_CAN_MODE");
  j["machine"] = pendant::bench::machine();
  j["can_mode"] = mode ? mode : "unknown (not run through launch/with-bus)";

  // 1. encode / decode cost
  for (std::size_t n : {4u, 6u, 8u}) {
    dc::RawCommand cmd;
    cmd.count = static_cast<std::uint8_t>(n);
    for (std::size_t i = 0; i < n; ++i) cmd.cmd[i] = static_cast<std::int16_t>(1000 + 500 * i);
    dc::FrameBatch batch;
    const Summary enc = time_per_call(
        [&](int i) {
          cmd.cmd[0] = static_cast<std::int16_t>(i & 0x1FFF);
          dc::encode(cmd, {16, 10, static_cast<std::uint8_t>(i)}, batch);
          g_sink = batch.frames[0].data[0];
        },
        200, 2000);
    dc::Decoder dec;
    dc::Transfer t;
    dc::encode(cmd, {16, 10, 0}, batch);
    const Summary decd = time_per_call(
        [&](int) {
          for (const auto& f : batch.view()) dec.feed(f, 0, t);
          g_sink = static_cast<std::uint8_t>(t.raw_command.count);
        },
        200, 2000);
    std::printf(
        "encode RawCommand %zu ESCs (%zu frames): median %.1f ns, p99 %.1f ns; decode median %.1f "
        "ns\n",
        n, batch.count, enc.median, enc.p99, decd.median);
    j["encode_ns_per_command"][std::to_string(n) + "_escs"] = to_json(enc, "ns");
    j["decode_ns_per_command"][std::to_string(n) + "_escs"] = to_json(decd, "ns");
  }

  // 2. latency on the bus
  if (!no_bus) {
    try {
      sc::SocketCan tx = sc::SocketCan::open(iface);
      sc::Options ro;
      ro.receive_buffer_bytes = 4 << 20;
      sc::SocketCan rx = sc::SocketCan::open(iface, ro);
      const auto count = static_cast<std::size_t>(seconds * rate_hz);
      std::vector<std::atomic<std::uint64_t>> sent_ns(
          count);  // written by sender, read by receiver
      std::vector<double> user_us, kernel_us;
      user_us.reserve(count);
      kernel_us.reserve(count);
      std::atomic<bool> stop{false};
      std::thread receiver([&] {
        sc::RxFrame f;
        dc::Decoder dec;
        dc::Transfer t;
        while (!stop) {
          if (!rx.receive(f, 10)) continue;
          const std::uint64_t t_user = monotonic_ns();
          if (dec.feed(f.frame, 0, t).outcome != dc::FeedResult::kComplete) continue;
          // Sequence number k is carried in cmd[1] (14 bits) + cmd[2] (high part).
          const auto k = static_cast<std::size_t>(t.raw_command.cmd[1]) |
                         static_cast<std::size_t>(t.raw_command.cmd[2]) << 13;
          const std::uint64_t sent = k < count ? sent_ns[k].load(std::memory_order_acquire) : 0;
          if (sent == 0) continue;
          user_us.push_back(static_cast<double>(t_user - sent) * 1e-3);
          if (f.timestamp_ns)
            kernel_us.push_back(
                static_cast<double>(static_cast<std::int64_t>(f.timestamp_ns - sent)) * 1e-3);
        }
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const auto period = static_cast<std::uint64_t>(1e9 / rate_hz);
      const std::uint64_t start = monotonic_ns() + 1'000'000;
      dc::FrameBatch batch;
      dc::RawCommand cmd;
      cmd.count = 4;
      std::vector<double> late_us;
      for (std::size_t k = 0; k < count; ++k) {
        const std::uint64_t due = start + k * period;
        pendant::rt::sleep_until_ns(due);
        late_us.push_back(static_cast<double>(monotonic_ns() - due) * 1e-3);
        cmd.cmd[1] = static_cast<std::int16_t>(k & 0x1FFF);
        cmd.cmd[2] = static_cast<std::int16_t>(k >> 13);
        dc::encode(cmd, {16, 10, static_cast<std::uint8_t>(k)}, batch);
        sent_ns[k].store(monotonic_ns(), std::memory_order_release);
        tx.send_transfer(batch.view());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      stop = true;
      receiver.join();
      const Summary us = summarize(user_us), ks = summarize(kernel_us), ls = summarize(late_us);
      std::printf(
          "vcan latency at %.0f Hz over %.0f s (%s): send->recv median %.1f us, p99 %.1f us, max "
          "%.1f us "
          "(received %zu/%zu); send->kernel rx timestamp median %.1f us, p99 %.1f us; "
          "pacing lateness median %.1f us, p99 %.1f us\n",
          rate_hz, seconds, mode ? mode : "?", us.median, us.p99, us.max, us.n, count, ks.median,
          ks.p99, ls.median, ls.p99);
      j["vcan_latency"] = {{"rate_hz", rate_hz},
                           {"seconds", seconds},
                           {"commands_sent", count},
                           {"tx_dropped", tx.counters().tx_dropped},
                           {"send_to_user_receive_us", to_json(us, "us")},
                           {"send_to_kernel_timestamp_us", to_json(ks, "us")},
                           {"sender_wakeup_lateness_us", to_json(ls, "us")}};
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pendant_can_bench: %s (run it through launch/with-bus)\n", e.what());
      return 2;
    }
  }
  std::ofstream(out_path) << j.dump(2) << "\n";
  std::printf("wrote %s\n", out_path.c_str());
  return 0;
}
