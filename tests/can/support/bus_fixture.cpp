#include "bus_fixture.hpp"

#include <ctime>

namespace pendant::cantest {

dronecan::RawCommand sequence_command(std::uint64_t k, std::size_t n_escs) noexcept {
  dronecan::RawCommand c;
  c.count = static_cast<std::uint8_t>(n_escs);
  for (std::size_t i = 0; i < n_escs; ++i)
    c.cmd[i] = static_cast<std::int16_t>((k * 13 + i * 997) % 8192);
  return c;
}

SendStats send_stream(socketcan::SocketCan& can, std::size_t n_escs, double rate_hz,
                      std::uint64_t count, std::uint8_t source_node) {
  SendStats s;
  const auto period = static_cast<std::uint64_t>(1e9 / rate_hz);
  const std::uint64_t start = monotonic_ns() + 1'000'000;
  const std::uint64_t dropped_before = can.counters().tx_dropped;
  dronecan::FrameBatch batch;
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::uint64_t due = start + k * period;
    rt::sleep_until_ns(due);
    const double late_ms =
        static_cast<double>(static_cast<std::int64_t>(monotonic_ns() - due)) * 1e-6;
    if (late_ms > s.max_late_ms) s.max_late_ms = late_ms;
    dronecan::encode(sequence_command(k, n_escs),
                     {16, source_node, static_cast<std::uint8_t>(k % 32)}, batch);
    s.frames_sent += can.send_transfer(batch.view());
    ++s.transfers;
  }
  s.dropped = can.counters().tx_dropped - dropped_before;
  return s;
}

namespace {
std::vector<esc_sim::EscNode> make_escs(std::size_t n) {
  std::vector<esc_sim::EscNode> v;
  for (std::size_t i = 0; i < n; ++i) {
    esc_sim::EscConfig c;
    c.node_id = static_cast<std::uint8_t>(20 + i);
    c.esc_index = static_cast<std::uint8_t>(i);
    c.watchdog_timeout_s = 0.5;  // generous: UML scheduling hiccups must not trip it mid-stream
    v.emplace_back(c);
  }
  return v;
}

struct SocketSink final : esc_sim::FrameSink {
  explicit SocketSink(socketcan::SocketCan& c) : can(c) {}
  void send(const dronecan::CanFrame& f) noexcept override { can.send(f); }
  socketcan::SocketCan& can;
};
socketcan::Options receive_options() {
  socketcan::Options o;
  o.receive_buffer_bytes = 8 << 20;  // ~10 s of 3-frame commands: a stalled receiver loses nothing
  return o;
}
struct NullSink final : esc_sim::FrameSink {
  void send(const dronecan::CanFrame&) noexcept override {}
};
}  // namespace

EscBank::EscBank(std::size_t n_escs, std::uint8_t source_node, bool send_status)
    : n_escs_(n_escs),
      source_(source_node),
      send_status_(send_status),
      can_(socketcan::SocketCan::open("vcan0", receive_options())),
      escs_(make_escs(n_escs)),
      thread_([this] { run(); }) {}

EscBank::~EscBank() {
  stop();
}

void EscBank::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void EscBank::run() {
  SocketSink socket_sink(can_);
  NullSink null_sink;
  esc_sim::FrameSink& sink =
      send_status_ ? static_cast<esc_sim::FrameSink&>(socket_sink) : null_sink;
  socketcan::RxFrame rx;
  dronecan::Transfer t;
  while (!stop_.load(std::memory_order_relaxed)) {
    const bool got = can_.receive(rx, 5);
    const std::uint64_t now = monotonic_ns();
    if (got) {
      for (auto& e : escs_) e.on_frame(rx.frame, now);
      if (checker_.feed(rx.frame, now, t).outcome == dronecan::FeedResult::kComplete &&
          t.kind == dronecan::MessageKind::kRawCommand && t.source_node == source_) {
        const dronecan::RawCommand want = sequence_command(in_sequence_, n_escs_);
        bool same = t.raw_command.count == want.count && t.transfer_id == in_sequence_ % 32;
        for (std::size_t i = 0; same && i < want.count; ++i)
          same = t.raw_command.cmd[i] == want.cmd[i];
        if (same) {
          ++in_sequence_;
        } else {
          ++mismatches_;
        }
      }
    }
    for (auto& e : escs_) e.poll(now, sink);
  }
}

}  // namespace pendant::cantest
