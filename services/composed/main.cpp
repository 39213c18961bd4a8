// pendant-composed: the services as threads of one process (README.md): the same nodes as the
// separate executables (each service's node library), each with its own participant and lifecycle,
// run by service::run_nodes.
//
//   pendant-composed [--chain] --node "esc_output --platform pt --can vcan0" --node controller ...
//
// Each --node is one service's name and then exactly the command line its own executable takes,
// split into words as CLI11 splits a command line ('...' and "..." group words). The nodes are
// configured in the order given.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "controller_node.hpp"
#include "esc_output_node.hpp"
#include "estimator_node.hpp"
#include "imu_ingest_node.hpp"

namespace {

using pendant::service::service_kind;
using pendant::service::ServiceKind;

constexpr ServiceKind kServices[] = {
    service_kind<pendant::esc_output::EscOutputNode>("esc_output"),
    service_kind<pendant::controller::ControllerNode>("controller"),
    service_kind<pendant::estimator::EstimatorNode>("estimator"),
    service_kind<pendant::imu_ingest::ImuIngestNode>("imu_ingest"),
};

// The sample path's stages in order: each reads what the one before it writes (--chain).
constexpr std::string_view kSamplePath[] = {"imu_ingest", "estimator", "controller", "esc_output"};

std::string service_names() {
  std::string names;
  for (const auto& k : kServices) names += (names.empty() ? "" : ", ") + std::string(k.name);
  return names;
}

int fail(const std::string& message) {
  std::fprintf(stderr, "pendant-composed: error: %s\n", message.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // Block SIGINT/SIGTERM before any thread (the nodes', DDS's) exists: all inherit the mask.
  pendant::dds::StopOnSignal stop;
  CLI::App app{"Pendant services as threads of one process (" + service_names() + ")",
               "pendant-composed"};
  std::vector<std::string> specs;
  bool chain = false;
  app.add_flag("--chain", chain,
               "run each stage of the sample path (imu_ingest -> estimator -> controller -> "
               "esc_output) also on the thread of the stage before it, right after its writes, and "
               "imu_ingest on the DDS vendor's thread that delivers its sensor samples: no thread "
               "hand-off inside the process (service_node.hpp, \"Chaining\")");
  app.add_option("--node", specs,
                 "\"SERVICE [ARGS...]\": run SERVICE with the command line ARGS of its own "
                 "executable (repeat, in start order; --node \"SERVICE --help\" lists them)")
      ->required()
      ->type_name("\"SERVICE [ARGS...]\"");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  std::vector<std::unique_ptr<pendant::service::ServiceNode>> nodes;
  std::map<std::string, std::string> instances;  // instance name -> its --node
  for (const auto& spec : specs) {
    auto words = CLI::detail::split_up(spec);
    std::erase(words, std::string{});
    if (words.empty()) return fail("--node \"\": give a service (" + service_names() + ")");
    const auto* kind = std::find_if(std::begin(kServices), std::end(kServices),
                                    [&](const ServiceKind& k) { return k.name == words.front(); });
    if (kind == std::end(kServices)) {
      return fail("--node \"" + spec + "\": no service '" + words.front() + "' (" +
                  service_names() + ")");
    }
    const std::string program = "pendant-composed --node " + words.front();
    try {
      auto parsed = pendant::service::parse_node(
          *kind, std::vector<std::string>(words.begin() + 1, words.end()), program);
      if (!parsed.node) return parsed.status;
      const auto& options = parsed.node->options();
      if (const auto [at, fresh] = instances.emplace(options.instance, spec); !fresh) {
        return fail("--node \"" + spec + "\" and --node \"" + at->second + "\": two nodes named '" +
                    options.instance + "' (give one --name)");
      }
      if (!nodes.empty() && options.dds.vendor != nodes.front()->options().dds.vendor) {
        const auto& first = nodes.front()->options();
        return fail("one DDS vendor per process: " + first.instance + " on " +
                    std::string(pendant::dds::to_string(first.dds.vendor)) + ", " +
                    options.instance + " on " +
                    std::string(pendant::dds::to_string(options.dds.vendor)) +
                    " (run the services as separate processes to mix vendors)");
      }
      nodes.push_back(std::move(parsed.node));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: error: %s\n", words.front().c_str(), e.what());
      return 2;
    }
  }
  if (chain) {
    for (std::size_t stage = 0; stage + 1 < std::size(kSamplePath); ++stage) {
      for (auto& from : nodes) {
        if (from->options().service != kSamplePath[stage]) continue;
        for (auto& to : nodes) {
          if (to->options().service == kSamplePath[stage + 1]) from->chain_to(to.get());
        }
      }
    }
  }
  return pendant::service::run_nodes(nodes, stop);
}
