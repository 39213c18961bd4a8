// pendant_dds_test_driver: one side of an inter-process DDS test (tests/dds/dds_process_test.py
// starts the pairs). Every subcommand takes --dds and --domain; it prints progress lines on stdout
// (flushed) and exits 0 on success, 1 on a failed check, 2 on a configuration error.
//
//   interop-pub / interop-sub   every topic type, random-filled samples, every field compared
//   reliable-pub / reliable-sub N samples on a reliable keep-all topic, all received in order
//   deadline-pub / deadline-sub none missed while the writer is on time; then it stops and both
//                               requested and offered deadline missed must fire
//   latejoin-pub / latejoin-sub transient-local state: a late reader gets the last value only
//   own-writer / own-reader     exclusive ownership: reader prints every change of owner
#include <CLI/CLI.hpp>

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <thread>
#include <tuple>

#include "pendant/dds/dds.hpp"
#include "pendant/dds/qos_profile.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/rt/clock.hpp"

namespace {

using namespace std::chrono_literals;
namespace dds = pendant::dds;
namespace msg = pendant::msg;
using Clock = std::chrono::steady_clock;

/// printf + newline + flush: the orchestrator reads these lines as they come.
[[gnu::format(printf, 1, 2)]] void say(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  std::vprintf(fmt, ap);
  va_end(ap);
  std::printf("\n");
  std::fflush(stdout);
}

/// Sample k of type T in the deterministic sequence both sides generate from the seed.
template <typename T>
T expected_sample(std::uint64_t seed, std::size_t type_index, std::size_t k) {
  std::mt19937_64 rng(seed * 1000003ULL + type_index * 7919ULL + k);
  T s{};
  msg::random_fill(s, rng);
  return s;
}

template <typename Tuple, typename F, std::size_t... I>
void for_each_type_impl(F&& f, std::index_sequence<I...>) {
  (f(std::tuple_element_t<I, Tuple>{}, std::integral_constant<std::size_t, I>{}), ...);
}
/// Calls f(T{}, index) for every topic type.
template <typename F>
void for_each_topic(F&& f) {
  for_each_type_impl<msg::AllTopics>(std::forward<F>(f),
                                     std::make_index_sequence<std::tuple_size_v<msg::AllTopics>>{});
}

template <typename... T>
auto make_writers(dds::Participant& p, const std::string& profile, std::tuple<T...>*) {
  return std::make_tuple(p.create_writer<T>(profile)...);
}
template <typename... T>
auto make_readers(dds::Participant& p, const std::string& profile, std::tuple<T...>*) {
  return std::make_tuple(p.create_reader<T>(profile)...);
}

bool wait_until(auto&& pred, std::chrono::nanoseconds timeout, const dds::StopOnSignal& stop) {
  const auto end = Clock::now() + timeout;
  while (!pred()) {
    if (Clock::now() > end || stop.requested()) return false;
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

dds::ParticipantOptions named(std::string name) {
  dds::ParticipantOptions o;
  o.name = std::move(name);
  return o;
}

struct Common {
  dds::ParticipantOptions options = named("pendant_dds_test_driver");
  std::uint64_t seed = 1;
  std::size_t count = 5;
  double timeout_s = 15.0;
  std::chrono::nanoseconds timeout() const {
    return std::chrono::nanoseconds(static_cast<std::int64_t>(timeout_s * 1e9));
  }
};

// ---- interop ----

int interop_pub(const Common& c, const dds::StopOnSignal& stop) {
  dds::Participant p(c.options);
  // Reliable, transient-local, keep-last 100: order of process start does not matter.
  auto writers = make_writers(p, "diagnostics", static_cast<msg::AllTopics*>(nullptr));
  const bool matched = wait_until(
      [&] {
        return std::apply([](auto&... w) { return ((w.status().matched_readers > 0) && ...); },
                          writers);
      },
      c.timeout(), stop);
  if (!matched) {
    say("FAIL: not every writer matched a reader within %.1f s", c.timeout_s);
    return 1;
  }
  bool ok = true;
  for_each_topic([&](auto t, auto index) {
    using T = decltype(t);
    auto& w = std::get<decltype(index)::value>(writers);
    for (std::size_t k = 0; k < c.count; ++k)
      ok = w.write(expected_sample<T>(c.seed, index, k)) && ok;
  });
  say("published %zu samples of %zu types", c.count, std::tuple_size_v<msg::AllTopics>);
  // Stay until every reader acknowledged, or until the orchestrator, which has seen the reader
  // pass, stops us (a reader that left may never send its last acknowledgement).
  wait_until(
      [&] {
        return std::apply(
            [](auto&... w) {
              return (w.wait_for_acknowledgments(std::chrono::milliseconds(20)) && ...);
            },
            writers);
      },
      c.timeout(), stop);
  return ok ? 0 : 1;
}

int interop_sub(const Common& c, const dds::StopOnSignal& stop) {
  dds::Participant p(c.options);
  auto readers = make_readers(p, "diagnostics", static_cast<msg::AllTopics*>(nullptr));
  dds::WaitSet ws(p);
  std::apply([&](auto&... r) { (ws.attach(r), ...); }, readers);
  constexpr std::size_t kTypes = std::tuple_size_v<msg::AllTopics>;
  std::array<std::size_t, kTypes> received{};
  // Which expected samples have been seen. Keyed types (several instances) may arrive in another
  // order than written, so each sample is matched against the expected ones not yet seen.
  std::array<std::vector<bool>, kTypes> seen;
  for (auto& v : seen) v.assign(c.count, false);
  int mismatches = 0;
  const auto end = Clock::now() + c.timeout();
  auto done = [&] {
    for (auto n : received) {
      if (n < c.count) return false;
    }
    return true;
  };
  while (!done() && Clock::now() < end && !stop.requested()) {
    ws.wait(100ms);
    for_each_topic([&](auto t, auto index) {
      using T = decltype(t);
      constexpr std::size_t i = decltype(index)::value;
      T got{};
      while (std::get<i>(readers).take(got)) {
        ++received[i];
        std::vector<std::string> best;
        std::size_t best_k = c.count;
        for (std::size_t k = 0; k < c.count; ++k) {
          if (seen[i][k]) continue;
          std::vector<std::string> d;
          msg::diff(expected_sample<T>(c.seed, i, k), got, "", d);
          if (best_k == c.count || d.size() < best.size()) {
            best = std::move(d);
            best_k = k;
          }
          if (best.empty()) break;
        }
        if (best_k == c.count) {
          ++mismatches;
          say("MISMATCH %s: more samples than written",
              std::string(msg::Traits<T>::kTypeName).c_str());
          continue;
        }
        seen[i][best_k] = true;
        for (const auto& field : best) {
          ++mismatches;
          say("MISMATCH %s sample %zu field %s", std::string(msg::Traits<T>::kTypeName).c_str(),
              best_k, field.c_str());
        }
      }
    });
  }
  std::this_thread::sleep_for(300ms);  // let the last acknowledgements go out before leaving
  bool ok = mismatches == 0;
  for_each_topic([&](auto t, auto index) {
    using T = decltype(t);
    const std::size_t n = received[decltype(index)::value];
    say("%s %s: %zu of %zu samples", n == c.count ? "ok" : "FAIL",
        std::string(msg::Traits<T>::kTypeName).c_str(), n, c.count);
    ok = ok && n == c.count;
  });
  return ok ? 0 : 1;
}

// ---- reliable: N of N in order ----

/// Waits for the harness's "go" on stdin (sent once the reader reports its match).
bool wait_for_go(const Common& c) {
  pollfd in{STDIN_FILENO, POLLIN, 0};
  char go[8] = {};
  return ::poll(&in, 1, static_cast<int>(c.timeout_s * 1000)) == 1 &&
         ::read(STDIN_FILENO, go, 3) > 0 && std::strncmp(go, "go", 2) == 0;
}

int reliable_pub(const Common& c, const dds::StopOnSignal& stop) {
  dds::Participant p(c.options);
  auto w = p.create_writer<msg::DisturbanceCommand>("event");
  if (!wait_until([&] { return w.status().matched_readers > 0; }, c.timeout(), stop)) {
    say("FAIL: no reader matched");
    return 1;
  }
  // Discovery is asymmetric: this writer may match the reader before the reader matches it, and a
  // volatile reader drops what was written before that (seen once across vendors on a loaded
  // host: 0 of 2000). The harness says "go" on stdin once the reader reports its match.
  say("writer matched; waiting for go");
  if (!wait_for_go(c)) {
    say("FAIL: no go from the harness (the reader never matched this writer)");
    return 1;
  }
  msg::DisturbanceCommand s{};
  std::size_t refused = 0;
  for (std::size_t i = 0; i < c.count; ++i) {
    s.header.seq = i;
    s.header.timestamp = pendant::rt::monotonic_ns();
    s.request_id = 1000 + i;
    // A KEEP_ALL writer refuses (after max_blocking_time) while its history is full of samples
    // not yet acknowledged; the application retries. Every accepted sample must arrive, in order.
    while (!w.write(s)) {
      if (++refused > 100) {
        say("FAIL: writer refused sample %zu 100 times", i);
        return 1;
      }
    }
  }
  say("published %zu, refused and retried %zu", c.count, refused);
  wait_until([&] { return w.wait_for_acknowledgments(std::chrono::milliseconds(20)); }, c.timeout(),
             stop);  // as in interop_pub
  return 0;
}

int reliable_sub(const Common& c, const dds::StopOnSignal& stop) {
  dds::Participant p(c.options);
  auto r = p.create_reader<msg::DisturbanceCommand>("event");
  dds::WaitSet ws(p);
  ws.attach(r);
  std::size_t next = 0;
  std::size_t out_of_order = 0;
  const auto end = Clock::now() + c.timeout();
  msg::DisturbanceCommand s{};
  bool announced = false;
  while (next < c.count && Clock::now() < end && !stop.requested()) {
    ws.wait(100ms);
    if (!announced && r.status().matched_writers > 0) {
      say("reader matched");  // the harness tells the writer to start (reliable_pub)
      announced = true;
    }
    while (r.take(s)) {
      if (s.header.seq != next || s.request_id != 1000 + next) ++out_of_order;
      next = s.header.seq + 1;
    }
  }
  std::this_thread::sleep_for(300ms);  // let the last acknowledgements go out before leaving
  say("received up to %zu of %zu, out of order %zu, lost %u", next, c.count, out_of_order,
      r.status().samples_lost);
  return (next == c.count && out_of_order == 0) ? 0 : 1;
}

// ---- deadline ----

/// Deadline periods wholly inside `span_ns`: how many deadline misses a stall that long can
/// explain.
std::uint64_t periods_in(std::uint64_t span_ns, std::uint64_t deadline_ns) {
  return span_ns / deadline_ns;
}

int deadline_pub(const Common& c, const dds::StopOnSignal& stop) {
  dds::Participant p(c.options);
  auto w = p.create_writer<msg::Velocity>("sensor");
  if (!wait_until([&] { return w.status().matched_readers > 0; }, c.timeout(), stop)) {
    say("FAIL: no reader matched");
    return 1;
  }
  say("writer matched; waiting for go");  // as reliable_pub: discovery is asymmetric
  if (!wait_for_go(c)) {
    say("FAIL: no go from the harness (the reader never matched this writer)");
    return 1;
  }
  const std::uint64_t deadline_ns = 20'000'000;  // the sensor profile's (deploy/dds/*.xml)
  msg::Velocity v{};
  // 1 s at 100 Hz, the velocity sensor's rate, on an absolute schedule. The vendor stamps a write
  // somewhere between our reading of the clock before it and after it, so the longest the stream
  // can have paused before write i is (after write i) - (before write i-1). Only such pauses
  // (this process not run on a loaded machine) may explain a missed deadline while writing: one
  // per whole deadline period inside them.
  std::uint64_t explained = 0, longest_ns = 0, before_prev = 0;
  const std::uint64_t start = pendant::rt::monotonic_ns();
  for (std::uint64_t i = 0; i < 100; ++i) {
    pendant::rt::sleep_until_ns(start + i * 10'000'000);
    const std::uint64_t before = pendant::rt::monotonic_ns();
    v.header.seq = i;
    v.header.timestamp = v.header.timestamp_sample = before;
    w.write(v);
    const std::uint64_t after = pendant::rt::monotonic_ns();
    if (i > 0) {
      longest_ns = std::max(longest_ns, after - before_prev);
      explained += periods_in(after - before_prev, deadline_ns);
    }
    before_prev = before;
  }
  const auto on_time = w.status().offered_deadline_missed;
  explained += periods_in(pendant::rt::monotonic_ns() - before_prev, deadline_ns);
  say("stopped writing; offered deadline missed while writing: %u (pauses explain %llu; longest "
      "possible pause %.1f ms)",
      on_time, static_cast<unsigned long long>(explained), static_cast<double>(longest_ns) * 1e-6);
  std::this_thread::sleep_for(300ms);
  const auto after = w.status().offered_deadline_missed;
  say("offered deadline missed after 300 ms of silence: %u", after);
  if (on_time > explained) say("FAIL: a deadline was missed while the writer was on time");
  if (after <= on_time) say("FAIL: no offered deadline missed after the writer stopped");
  return (on_time <= explained && after > on_time) ? 0 : 1;
}

int deadline_sub(const Common& c, const dds::StopOnSignal& stop) {
  dds::Participant p(c.options);
  auto r = p.create_reader<msg::Velocity>("sensor");
  const dds::QosProfile profile =
      dds::QosProfiles::load(dds::find_qos_dir() / "cyclonedds_profiles.xml", true)
          .reader("sensor");
  const auto deadline = profile.deadline.value_or(1s);
  const auto deadline_ns = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(deadline).count());
  dds::WaitSet ws(p);
  ws.attach(r);
  msg::Velocity v{};
  std::size_t n = 0;
  bool announced = false;
  // While samples flow, a requested deadline may only be missed where the stream really paused
  // between two samples as this reader took them (a late writer, or this reader not run on a
  // loaded machine: either way the gap between takes holds the pause); one miss per whole deadline
  // period inside such a gap, nothing else.
  std::uint64_t explained = 0;
  std::uint32_t on_time_missed = 0;
  std::uint64_t last = 0;
  const auto end = Clock::now() + c.timeout();
  // Receive until the stream has been silent for 5 deadline periods.
  while (Clock::now() < end && !stop.requested()) {
    ws.wait(5ms);
    if (!announced && r.status().matched_writers > 0) {
      say("reader matched");  // the harness tells the writer to start
      announced = true;
    }
    const std::uint64_t now = pendant::rt::monotonic_ns();
    bool got = false;
    while (r.take(v)) {
      if (n > 0 && !got) explained += periods_in(now - last, deadline_ns);  // gap before this take
      ++n;
      last = now;
      got = true;
    }
    if (got) on_time_missed = r.status().requested_deadline_missed;
    if (n > 0 && now - last > 5 * deadline_ns) break;
  }
  const auto at_stop = r.status().requested_deadline_missed;
  say("requested deadline missed while samples flowed: %u (pauses explain %llu)", on_time_missed,
      static_cast<unsigned long long>(explained));
  if (on_time_missed > explained) say("FAIL: a deadline was missed while the writer was on time");
  // 10 more deadline periods of silence: the status must keep firing, about once per period.
  std::this_thread::sleep_for(10 * deadline);
  const auto later = r.status().requested_deadline_missed;
  say("received %zu; requested deadline missed: %u when the writer went silent, %u after %lld ms "
      "more (deadline %lld ms)",
      n, at_stop, later,
      static_cast<long long>(
          std::chrono::duration_cast<std::chrono::milliseconds>(10 * deadline).count()),
      static_cast<long long>(
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline).count()));
  // Lower bound: at least 3 of the ~10 expected in that window (scheduling on a loaded machine).
  return (n > 0 && on_time_missed <= explained && at_stop >= 1 && later >= at_stop + 3) ? 0 : 1;
}

// ---- transient-local late joiner ----

int latejoin_pub(const Common& c, const dds::StopOnSignal& stop) {
  dds::Participant p(c.options);
  auto w = p.create_writer<msg::ActiveController>("state");
  msg::ActiveController s{};
  for (std::uint64_t i = 1; i <= c.count; ++i) {
    s.header.seq = i;
    s.last_request_id = i;
    std::snprintf(s.controller_name.data(), s.controller_name.size(), "controller_%llu",
                  static_cast<unsigned long long>(i));
    w.write(s);
  }
  say("published %zu states", c.count);
  wait_until([] { return false; }, c.timeout(), stop);  // until SIGTERM
  return 0;
}

int latejoin_sub(const Common& c, const dds::StopOnSignal& stop) {
  dds::Participant p(c.options);
  auto r = p.create_reader<msg::ActiveController>("state");
  dds::WaitSet ws(p);
  ws.attach(r);
  std::vector<std::uint64_t> got;
  msg::ActiveController s{};
  const auto end = Clock::now() + c.timeout();
  while (got.empty() && Clock::now() < end && !stop.requested()) {
    ws.wait(100ms);
    while (r.take(s)) got.push_back(s.last_request_id);
  }
  // Anything older than the last value would arrive right behind it: wait a little for it.
  std::this_thread::sleep_for(300ms);
  while (r.take(s)) got.push_back(s.last_request_id);
  const std::string want_name = "controller_" + std::to_string(c.count);
  say("late joiner got %zu sample(s), last request id %llu (want exactly one, %zu)", got.size(),
      static_cast<unsigned long long>(got.empty() ? 0 : got.back()), c.count);
  return (got.size() == 1 && got.back() == c.count && want_name == s.controller_name.data()) ? 0
                                                                                             : 1;
}

// ---- exclusive ownership ----

int own_writer(const Common& c, const dds::StopOnSignal& stop, std::int32_t strength, double rate) {
  dds::Participant p(c.options);
  auto w = p.create_writer<msg::WrenchCommand>("command", {.ownership_strength = strength});
  msg::WrenchCommand s{};
  s.channel = 0;  // competing writers must write the same instance
  s.controller_instance = static_cast<std::uint32_t>(strength);
  s.controller = msg::ControllerKind::CONTROLLER_PDPLUS;
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate));
  auto next = Clock::now();
  bool announced = false;
  const auto end = Clock::now() + c.timeout();
  while (!stop.requested() && Clock::now() < end) {
    s.header.seq++;
    s.header.timestamp = s.header.timestamp_sample = pendant::rt::monotonic_ns();
    w.write(s);  // writing asserts MANUAL_BY_TOPIC liveliness
    if (!announced && w.status().matched_readers > 0) {
      say("writer %d matched", strength);
      announced = true;
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
  return 0;
}

int own_reader(const Common& c, const dds::StopOnSignal& stop) {
  dds::Participant p(c.options);
  auto r = p.create_reader<msg::WrenchCommand>("command");
  const dds::QosProfile profile =
      dds::QosProfiles::load(dds::find_qos_dir() / "cyclonedds_profiles.xml", true)
          .reader("command");
  say("LEASE %lld", static_cast<long long>(profile.lease_duration.value_or(0ns).count()));
  dds::WaitSet ws(p);
  ws.attach(r);
  msg::WrenchCommand s{};
  std::uint32_t owner = 0;
  std::uint64_t samples = 0;
  // Stalls of a writer as the reader sees them: missed deadlines plus liveliness losses. They tell
  // the orchestrator a legitimate hand-over (the stronger writer stalled beyond its deadline or
  // lease on a loaded machine) from ownership being ignored.
  std::int32_t last_not_alive = 0;
  std::uint32_t liveliness_drops = 0;
  auto stalls = [&] {
    const auto st = r.status();
    if (st.not_alive_writers > last_not_alive) ++liveliness_drops;
    last_not_alive = st.not_alive_writers;
    return st.requested_deadline_missed + liveliness_drops;
  };
  const auto end = Clock::now() + c.timeout();
  while (!stop.requested() && Clock::now() < end) {
    ws.wait(50ms);
    while (r.take(s)) {
      ++samples;
      if (s.controller_instance != owner) {
        owner = s.controller_instance;
        say("OWNER %u %llu stalls %u", owner,
            static_cast<unsigned long long>(pendant::rt::monotonic_ns()), stalls());
      }
    }
    stalls();
  }
  say("samples %llu", static_cast<unsigned long long>(samples));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  dds::StopOnSignal stop;  // first: every later thread inherits the blocked SIGINT/SIGTERM
  CLI::App app{"Pendant DDS test driver: one side of an inter-process DDS test"};
  app.require_subcommand(1);
  Common c;
  std::int32_t strength = 10;
  double rate = 500.0;
  auto add = [&](const char* name, const char* help) {
    auto* sc = app.add_subcommand(name, help);
    dds::add_cli_options(*sc, c.options);
    sc->add_option("--seed", c.seed, "random seed shared by both sides");
    sc->add_option("--count", c.count, "samples per type");
    sc->add_option("--timeout", c.timeout_s, "give up after this many seconds");
    return sc;
  };
  add("interop-pub", "write --count random samples of every topic type");
  add("interop-sub", "receive and compare them field by field");
  add("reliable-pub", "write --count samples on a reliable keep-all topic");
  add("reliable-sub", "check all arrive, in order");
  add("deadline-pub",
      "write at 100 Hz for 1 s, then stop; no offered-deadline-missed while on time");
  add("deadline-sub", "no requested-deadline-missed while samples flow; it fires after they stop");
  add("latejoin-pub", "write --count states (transient local), then wait for SIGTERM");
  add("latejoin-sub", "check a late reader gets exactly the last state");
  auto* ow = add("own-writer", "write wrench commands at --rate Hz with --strength until killed");
  ow->add_option("--strength", strength, "ownership strength (also the controller_instance)");
  ow->add_option("--rate", rate, "Hz");
  add("own-reader", "print OWNER <strength> <ns> on every change of owner");
  CLI11_PARSE(app, argc, argv);
  try {
    const std::string cmd = app.get_subcommands().front()->get_name();
    if (cmd == "interop-pub") return interop_pub(c, stop);
    if (cmd == "interop-sub") return interop_sub(c, stop);
    if (cmd == "reliable-pub") return reliable_pub(c, stop);
    if (cmd == "reliable-sub") return reliable_sub(c, stop);
    if (cmd == "deadline-pub") return deadline_pub(c, stop);
    if (cmd == "deadline-sub") return deadline_sub(c, stop);
    if (cmd == "latejoin-pub") return latejoin_pub(c, stop);
    if (cmd == "latejoin-sub") return latejoin_sub(c, stop);
    if (cmd == "own-writer") return own_writer(c, stop, strength, rate);
    if (cmd == "own-reader") return own_reader(c, stop);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pendant_dds_test_driver: %s\n", e.what());
    return 2;
  }
  return 2;
}
