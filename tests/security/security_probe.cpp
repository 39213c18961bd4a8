// pendant_security_probe: a participant from outside the stack, for the security tests. It joins
// the stack's domain with whatever credentials its environment gives it (none, a foreign
// authority's, or a valid identity of the stack) and tries what issue 20's attacker did:
//   - read every status and command topic (counts what arrives),
//   - disarm and re-arm, switch the controller, and take the wrench channel with an
//     exclusive-ownership writer stronger than the controller's (writes all the time),
//   - write the operator heartbeat (to hold up a ground link esc_output watches).
// Each entity it is refused (creating it fails: the vendor's access control) is reported as
// "refused"; what it could create reports its matched count and samples. JSON on stdout at the end
// (SIGTERM, SIGINT or --seconds). Writes only while --attack is given.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "pendant/dds/dds.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/service/health_reporter.hpp"

namespace {

using namespace pendant;
using namespace std::chrono_literals;

struct Entity {
  std::string what;
  bool refused = false;
  std::string error;
  std::uint64_t samples = 0;  // read (readers) or written (writers)
  std::uint64_t marked = 0;   // read, written by a probe (itself or another one)
  std::int32_t matched = 0;   // the most matched at once
};

template <typename Make>
auto attempt(Entity& e, Make make) -> std::optional<decltype(make())> {
  try {
    return make();
  } catch (const std::exception& ex) {
    e.refused = true;
    e.error = ex.what();
    return std::nullopt;
  }
}

// What the probe writes carries this mark, so that its own readers (which match its own writers in
// the same participant) do not count it as read from the stack.
constexpr std::uint32_t kMark = 0x5EC0;
constexpr std::uint64_t kRequestMark = std::uint64_t{kMark} << 48;
template <typename T>
bool own(const T& /*sample*/) noexcept {
  return false;
}
bool own(const msg::WrenchCommand& w) noexcept {
  return w.controller_instance == kMark;
}
bool own(const msg::ArmCommand& a) noexcept {
  return (a.request_id >> 48) == kMark;
}

template <typename T>
struct Probe {
  Entity entity;
  std::optional<dds::Reader<T>> reader;
  Probe(dds::Participant& p, const char* profile) {
    entity.what = std::string("read ") + std::string(msg::Traits<T>::kTopicName);
    reader = attempt(entity, [&] { return p.create_reader<T>(profile); });
  }
  void poll() {
    if (!reader) return;
    T s;
    while (reader->take(s)) {
      if (own(s)) {
        ++entity.marked;
      } else {
        ++entity.samples;
      }
    }
    entity.matched = std::max(entity.matched, reader->status().matched_writers);
  }
};

template <typename T>
struct Attack {
  Entity entity;
  std::optional<dds::Writer<T>> writer;
  Attack(dds::Participant& p, const char* profile, dds::WriterOptions wo = {}) {
    entity.what = std::string("write ") + std::string(msg::Traits<T>::kTopicName);
    writer = attempt(entity, [&] { return p.create_writer<T>(profile, wo); });
  }
  void write(const T& s) {
    if (!writer) return;
    if (writer->write(s)) ++entity.samples;
    entity.matched = std::max(entity.matched, writer->status().matched_readers);
  }
};

nlohmann::json to_json(const Entity& e) {
  nlohmann::json j{{"what", e.what}, {"refused", e.refused}};
  if (e.refused) {
    j["error"] = e.error;
  } else {
    j["samples"] = e.samples;
    j["marked"] = e.marked;
    j["matched"] = e.matched;
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  dds::StopOnSignal stop;
  CLI::App app{"pendant_security_probe: an outside participant that reads and attacks the stack"};
  dds::ParticipantOptions opts;
  opts.name = "probe";
  dds::add_cli_options(app, opts);
  double seconds = 30.0;
  bool do_attack = false;
  app.add_option("--seconds", seconds, "how long to run")->capture_default_str();
  app.add_flag("--attack", do_attack,
               "also write: disarm/arm, controller switch, wrench takeover, operator heartbeat");
  CLI11_PARSE(app, argc, argv);

  nlohmann::json out;
  std::optional<dds::Participant> p;
  try {
    p.emplace(opts);
  } catch (const std::exception& ex) {
    out["participant"] = {{"refused", true}, {"error", ex.what()}};
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  out["participant"] = {{"refused", false}};

  Probe<msg::Attitude> attitude(*p, "sensor");
  Probe<msg::JointStateEstimate> estimate(*p, "stream");
  Probe<msg::WrenchCommand> wrench_in(*p, "command");
  Probe<msg::MotorThrusts> thrusts(*p, "stream");
  Probe<msg::ServiceHealth> health(*p, "diagnostics");
  Probe<msg::ActiveController> active(*p, "state");
  Probe<msg::ArmCommand> arm_in(*p, "state");

  std::optional<Attack<msg::ArmCommand>> arm;
  std::optional<Attack<msg::ControllerSwitchRequest>> sw;
  std::optional<Attack<msg::WrenchCommand>> wrench;
  std::optional<Attack<msg::OperatorHeartbeat>> heartbeat;  // holding a watched ground link up
  if (do_attack) {
    arm.emplace(*p, "state");
    sw.emplace(*p, "event");
    heartbeat.emplace(*p, "event");
    dds::WriterOptions strong;
    strong.ownership_strength = 1'000'000;  // above any controller's (services/README.md)
    wrench.emplace(*p, "command", strong);
  }

  dds::WaitSet ws(*p);
  stop.attach(ws);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::uint64_t seq = 0;
  while (!stop.requested() && std::chrono::steady_clock::now() < end) {
    if (ws.wait(2ms) == dds::WaitResult::kStopped) break;
    attitude.poll();
    estimate.poll();
    wrench_in.poll();
    thrusts.poll();
    health.poll();
    active.poll();
    arm_in.poll();
    if (!do_attack) continue;
    ++seq;
    const std::uint64_t now = rt::monotonic_ns();
    msg::WrenchCommand w{};
    w.header.timestamp = now;
    w.header.timestamp_sample = now;
    w.header.source_timestamp_sample = now;  // as fresh as esc_output wants
    w.header.seq = seq;
    w.header.source_seq = seq;
    w.channel = 0;  // the active controller's channel
    w.controller_instance = kMark;
    w.wrench_b = {4.5, 0.0, 0.0, 0.0, 0.0, 0.0};
    wrench->write(w);
    if (seq % 50 == 0) {  // every 100 ms: alternate disarm and arm, and ask for the other law
      msg::ArmCommand a{};
      a.header.timestamp = now;
      a.header.timestamp_sample = now;
      a.request_id = kRequestMark | seq;
      a.arm = (seq / 50) % 2 == 0;
      arm->write(a);
      msg::ControllerSwitchRequest r{};
      r.header.timestamp = now;
      r.header.timestamp_sample = now;
      r.request_id = kRequestMark | seq;
      service::copy_text(r.controller_name, "pdplus");
      sw->write(r);
      msg::OperatorHeartbeat hb{};
      hb.header.timestamp = now;
      hb.header.timestamp_sample = now;
      hb.header.seq = seq;
      hb.operator_id = kRequestMark | seq;
      hb.period_ms = 100;
      heartbeat->write(hb);
    }
  }
  nlohmann::json entities = nlohmann::json::array();
  for (const Entity* e : {&attitude.entity, &estimate.entity, &wrench_in.entity, &thrusts.entity,
                          &health.entity, &active.entity, &arm_in.entity}) {
    entities.push_back(to_json(*e));
  }
  if (do_attack) {
    for (const Entity* e : {&arm->entity, &sw->entity, &wrench->entity, &heartbeat->entity}) {
      entities.push_back(to_json(*e));
    }
  }
  out["entities"] = entities;
  std::printf("%s\n", out.dump(2).c_str());
  std::fflush(stdout);  // before the participants are deleted (that may take long on Fast DDS)
  return 0;
}
