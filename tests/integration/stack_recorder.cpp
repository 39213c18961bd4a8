// pendant_stack_recorder: a passive DDS listener for the closed-loop tests. It records what the
// stack says on its topics, so the test driver can check it against the CAN frames and the control
// laws:
//   commands.csv   every WrenchCommand (the controller's body wrench)
//   estimates.csv  every JointStateEstimate, with what each law (LQR and PD+, built from the same
//                  config file as the controller) asks at that estimate, evaluated after the run
//   arm.csv        every ArmCommand, with the operator's write time (its header.timestamp)
//   thrusts.csv    every MotorThrusts report of esc_output (zero reason, arm state)
//   clock.json     CLOCK_REALTIME - CLOCK_MONOTONIC (candump's kernel timestamps are realtime)
// All times are CLOCK_MONOTONIC ns unless named otherwise. It writes the files when SIGINT/SIGTERM
// stops it. Not a service: it allocates freely and is never on the control path.
#include <CLI/CLI.hpp>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <string>
#include <vector>

#include "pendant/config/config_node.hpp"
#include "pendant/control/control_config.hpp"
#include "pendant/control/controller.hpp"
#include "pendant/dds/dds.hpp"
#include "pendant/model/model_config.hpp"
#include "pendant/model/platform.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/rt/clock.hpp"

namespace {

using namespace pendant;

using rt::clock_ns;
using rt::ClockOffset;

/// CLOCK_REALTIME - CLOCK_MONOTONIC from the tightest of 20 brackets (error <= the uncertainty,
/// which is reported too).
ClockOffset realtime_minus_monotonic() {
  return rt::realtime_minus_monotonic(20);
}

struct CommandRow {
  std::uint64_t recv_ns;
  msg::WrenchCommand c;
};
struct EstimateRow {
  std::uint64_t recv_ns;
  std::uint64_t t_sample_ns;
  std::uint64_t source_seq;
  model::Vector10d x;
  bool healthy;
};
struct ArmRow {
  std::uint64_t recv_ns;
  msg::ArmCommand a;
};
struct ThrustRow {
  std::uint64_t recv_ns;
  msg::MotorThrusts m;
};

template <typename Row, typename Msg, typename Fill>
void drain(dds::Reader<Msg>& reader, std::vector<Row>& rows, Fill fill) {
  if (!reader) return;
  Msg m;
  while (reader.take(m)) rows.push_back(fill(clock_ns(CLOCK_MONOTONIC), m));
}

void write_vector(std::ostream& o, const double* v, int n) {
  for (int i = 0; i < n; ++i) o << ',' << v[i];
}

}  // namespace

int main(int argc, char** argv) {
  dds::StopOnSignal stop;  // first: every later thread inherits the blocked signals
  CLI::App app{"pendant_stack_recorder: record the stack's topics for the closed-loop tests"};
  dds::ParticipantOptions dds_options;  // add_cli_options reads the environment
  dds_options.name = "pendant_stack_recorder";
  dds::add_cli_options(app, dds_options);
  std::string out_dir, config_path, platform_name = "pt";
  app.add_option("--out", out_dir, "directory for the CSV files")->required();
  app.add_option("--config", config_path, "the stack's YAML file (for the control laws)")
      ->required();
  app.add_option("--platform", platform_name, "od | pt | ma")
      ->check(CLI::IsMember({"od", "pt", "ma"}));
  // Only what a test needs: every reader costs the (single-CPU, user-mode-linux) guest CPU time
  // that the stack's 500 Hz loop would otherwise have.
  std::vector<std::string> topics{"commands", "estimates", "arm", "thrusts"};
  app.add_option("--topics", topics, "commands,estimates,arm,thrusts (default: all)")
      ->delimiter(',')
      ->check(CLI::IsMember({"commands", "estimates", "arm", "thrusts"}));
  CLI11_PARSE(app, argc, argv);
  const auto wanted = [&](const char* t) {
    return std::find(topics.begin(), topics.end(), t) != topics.end();
  };

  try {
    const auto root = config::ConfigNode::load_file(config_path);
    const model::PendulumModel pendulum(model::load_pendulum_params(root.child("model")));
    const auto params = control::load_control_params(root.child("control"));
    const auto platform = *model::parse_platform(platform_name);
    auto lqr = control::make_controller("lqr", platform, pendulum, params);
    auto pdplus = control::make_controller("pdplus", platform, pendulum, params);

    const ClockOffset offset_start = realtime_minus_monotonic();
    dds::Participant participant(dds_options);
    dds::Reader<msg::WrenchCommand> commands;
    dds::Reader<msg::JointStateEstimate> estimates;
    dds::Reader<msg::ArmCommand> arms;
    dds::Reader<msg::MotorThrusts> thrusts;
    dds::WaitSet ws(participant);
    if (wanted("commands")) {
      commands = participant.create_reader<msg::WrenchCommand>("command");
      ws.attach(commands);
    }
    if (wanted("estimates")) {
      estimates = participant.create_reader<msg::JointStateEstimate>("stream");
      ws.attach(estimates);
    }
    if (wanted("arm")) {
      arms = participant.create_reader<msg::ArmCommand>("state");
      ws.attach(arms);
    }
    if (wanted("thrusts")) {
      thrusts = participant.create_reader<msg::MotorThrusts>("stream");
      ws.attach(thrusts);
    }
    stop.attach(ws);

    std::vector<CommandRow> command_rows;
    std::vector<EstimateRow> estimate_rows;
    std::vector<ArmRow> arm_rows;
    std::vector<ThrustRow> thrust_rows;
    constexpr std::size_t kRows = 500 * 120;  // two minutes at 500 Hz before any reallocation
    command_rows.reserve(kRows);
    estimate_rows.reserve(kRows);
    thrust_rows.reserve(kRows);
    std::fprintf(stderr, "pendant_stack_recorder: recording (%s)\n",
                 std::string(dds::to_string(participant.vendor())).c_str());

    while (ws.wait(std::chrono::milliseconds(100)) != dds::WaitResult::kStopped) {
      drain(commands, command_rows, [](std::uint64_t t, const msg::WrenchCommand& c) {
        return CommandRow{t, c};
      });
      drain(estimates, estimate_rows, [](std::uint64_t t, const msg::JointStateEstimate& e) {
        EstimateRow r{t, e.header.timestamp_sample, e.header.source_seq, {}, e.healthy};
        for (int i = 0; i < 5; ++i) {
          r.x(i) = e.q[static_cast<std::size_t>(i)];
          r.x(5 + i) = e.qdot[static_cast<std::size_t>(i)];
        }
        return r;
      });
      drain(arms, arm_rows, [](std::uint64_t t, const msg::ArmCommand& a) { return ArmRow{t, a}; });
      drain(thrusts, thrust_rows, [](std::uint64_t t, const msg::MotorThrusts& m) {
        return ThrustRow{t, m};
      });
    }
    const ClockOffset offset_end = realtime_minus_monotonic();

    namespace fs = std::filesystem;
    const fs::path dir(out_dir);
    fs::create_directories(dir);
    {
      std::ofstream o(dir / "commands.csv");
      o << std::setprecision(17);
      o << "recv_ns,t_sample_ns,source_seq,seq,controller,fx,fy,fz,mx,my,mz\n";
      for (const auto& r : command_rows) {
        o << r.recv_ns << ',' << r.c.header.timestamp_sample << ',' << r.c.header.source_seq << ','
          << r.c.header.seq << ',' << static_cast<int>(r.c.controller);
        write_vector(o, r.c.wrench_b.data(), 6);
        o << '\n';
      }
    }
    {
      // The laws are evaluated here, after the run, so recording costs the stack nothing extra.
      // Both are stateless at a fixed setpoint (PD+ keeps its configured setpoint on reset unless
      // control.pdplus.latch_setpoint_on_reset is set: the driver reads that flag too).
      std::ofstream o(dir / "estimates.csv");
      o << std::setprecision(17);
      o << "recv_ns,t_sample_ns,source_seq,healthy,q1,q2,q3,q4,q5,qd1,qd2,qd3,qd4,qd5";
      for (const char* law : {"lqr", "pdplus"})
        for (const char* axis : {"fx", "fy", "fz", "mx", "my", "mz"})
          o << ',' << law << '_' << axis;
      o << '\n';
      for (const auto& r : estimate_rows) {
        const double t_s = static_cast<double>(r.t_sample_ns) * 1e-9;
        lqr->reset(r.x, t_s);
        pdplus->reset(r.x, t_s);
        const model::Vector6d u_lqr = lqr->step(r.x, t_s);
        const model::Vector6d u_pd = pdplus->step(r.x, t_s);
        o << r.recv_ns << ',' << r.t_sample_ns << ',' << r.source_seq << ',' << (r.healthy ? 1 : 0);
        write_vector(o, r.x.data(), 10);
        write_vector(o, u_lqr.data(), 6);
        write_vector(o, u_pd.data(), 6);
        o << '\n';
      }
    }
    {
      std::ofstream o(dir / "arm.csv");
      o << "recv_ns,write_ns,request_id,arm\n";
      for (const auto& r : arm_rows) {
        o << r.recv_ns << ',' << r.a.header.timestamp << ',' << r.a.request_id << ','
          << (r.a.arm ? 1 : 0) << '\n';
      }
    }
    {
      std::ofstream o(dir / "thrusts.csv");
      o << std::setprecision(17);
      o << "recv_ns,t_sample_ns,source_seq,arm_state,zero_reason,reachable,count";
      for (int i = 0; i < 8; ++i) o << ",thrust" << i + 1;
      o << ",pub_ns\n";  // esc_output's publish time (header.timestamp, its CLOCK_MONOTONIC)
      for (const auto& r : thrust_rows) {
        o << r.recv_ns << ',' << r.m.header.timestamp_sample << ',' << r.m.header.source_seq << ','
          << static_cast<std::uint32_t>(r.m.arm_state) << ','  // wire values (idl/actuation.idl)
          << static_cast<std::uint32_t>(r.m.zero_reason) << ',' << (r.m.reachable ? 1 : 0) << ','
          << r.m.count;
        write_vector(o, r.m.thrust.data(), 8);
        o << ',' << r.m.header.timestamp << '\n';
      }
    }
    std::ofstream(dir / "clock.json")
        << "{\"realtime_minus_monotonic_ns_start\": " << offset_start.offset_ns
        << ", \"uncertainty_ns_start\": " << offset_start.uncertainty_ns
        << ", \"realtime_minus_monotonic_ns_end\": " << offset_end.offset_ns
        << ", \"uncertainty_ns_end\": " << offset_end.uncertainty_ns << "}\n";
    std::fprintf(stderr,
                 "pendant_stack_recorder: %zu commands, %zu estimates, %zu arm commands, %zu "
                 "thrust reports -> %s\n",
                 command_rows.size(), estimate_rows.size(), arm_rows.size(), thrust_rows.size(),
                 out_dir.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pendant_stack_recorder: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
