// pendant-replay FILE: imu_ingest, the estimator and the controller re-run on a recording (see
// tools/replay/README.md). Writes <out>/replay.json (per-stage equality, chained differences) and
// <out>/replay.csv (q and wrench, recorded and replayed), and with --plot the figures.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "pendant/config/config_node.hpp"
#include "pendant/replay/load.hpp"
#include "pendant/replay/replay.hpp"

namespace {

nlohmann::json to_json(const pendant::replay::StageComparison& c) {
  return {{"replayed", c.replayed},
          {"recorded", c.recorded},
          {"matched", c.matched},
          {"exact", c.exact},
          {"max_abs_diff", c.max_abs_diff},
          {"first_difference", c.first_difference},
          {"without_inputs", c.without_inputs},
          {"without_inputs_at_start", c.without_inputs_at_start}};
}

std::filesystem::path default_config() {
  if (const char* e = std::getenv("PENDANT_CONFIG"); e != nullptr && *e != '\0') return e;
  return std::filesystem::path(PENDANT_SOURCE_DIR) / "deploy/config/pendant.yaml";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("pendant-replay: imu_ingest, estimator and controller re-run on an MCAP recording");
  std::string file, out = "replay";
  std::string config = default_config().string();
  pendant::replay::Options options;
  bool plot = false;
  app.add_option("FILE", file, "a pendant-record MCAP file")->required();
  app.add_option("--config", config,
                 "the stack config to replay with (the recording's: equal outputs)")
      ->capture_default_str();
  app.add_option("--out", out, "folder for replay.json, replay.csv (and the plots)")
      ->capture_default_str();
  app.add_option("--platform", options.platform, "od | pt | ma (default: the recorded commands')");
  app.add_option("--controller", options.controller,
                 "initial law lqr | pdplus (default: the recorded one)");
  app.add_flag("--plot", plot,
               "also draw q and the wrench, recorded against replayed (matplotlib)");
  CLI11_PARSE(app, argc, argv);
  try {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + file);
    const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                          std::istreambuf_iterator<char>()};
    pendant::replay::LoadReport lr;
    const auto run = pendant::replay::load(bytes, lr);
    if (!lr.error.empty()) throw std::runtime_error(file + ": " + lr.error);
    const auto root = pendant::config::ConfigNode::load_file(config);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = pendant::replay::run(run, root, options);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::filesystem::create_directories(out);
    nlohmann::json j;
    j["recording"] = file;
    j["config"] = config;
    j["complete_file"] = lr.complete;
    j["undecodable"] = lr.undecodable;
    j["platform"] = r.platform;
    j["controller"] = r.controller_name;
    j["replay_s"] = secs;
    j["estimator_unnamed"] = r.estimator_unnamed;
    j["estimator_after_unnamed"] = r.estimator_after_unnamed;
    j["estimator_missing_input"] = r.estimator_missing_input;
    j["estimator_seeded"] = r.estimator_seeded;
    j["per_stage"] = {{"ingest", to_json(r.ingest)},
                      {"estimator", to_json(r.estimator)},
                      {"controller", to_json(r.controller)}};
    j["chained"] = {{"estimate", to_json(r.chained_estimate)},
                    {"wrench", to_json(r.chained_wrench)},
                    {"seeded", r.chained_seeded},
                    {"skipped_at_start", r.chained_skipped_at_start},
                    {"max_abs_dq_rad", r.max_abs_dq},
                    {"rms_dq_rad", r.rms_dq},
                    {"max_abs_dwrench", r.max_abs_dwrench},
                    {"rms_dwrench", r.rms_dwrench}};
    std::ofstream(std::filesystem::path(out) / "replay.json") << j.dump(2) << "\n";
    std::ofstream csv(std::filesystem::path(out) / "replay.csv");
    csv << "t_s";
    for (int i = 1; i <= 5; ++i) csv << ",q" << i << "_recorded,q" << i << "_replayed";
    for (const char* a : {"Fx", "Fy", "Fz", "Mx", "My", "Mz"})
      csv << "," << a << "_recorded," << a << "_replayed";
    csv << "\n";
    csv.precision(17);
    for (const auto& p : r.points) {
      csv << p.t_s;
      for (std::size_t i = 0; i < 5; ++i) csv << "," << p.q_recorded[i] << "," << p.q_replayed[i];
      for (std::size_t i = 0; i < 6; ++i) {
        if (p.has_wrench) {
          csv << "," << p.wrench_recorded[i] << "," << p.wrench_replayed[i];
        } else {
          csv << ",,";
        }
      }
      csv << "\n";
    }
    csv.close();
    std::printf(
        "replayed %s in %.3f s: ingest %llu/%llu exact, estimator %llu/%llu, controller %llu/%llu; "
        "chained max |dq| %.3g rad, max |dwrench| %.3g -> %s/replay.json\n",
        file.c_str(), secs, static_cast<unsigned long long>(r.ingest.exact),
        static_cast<unsigned long long>(r.ingest.matched),
        static_cast<unsigned long long>(r.estimator.exact),
        static_cast<unsigned long long>(r.estimator.matched),
        static_cast<unsigned long long>(r.controller.exact),
        static_cast<unsigned long long>(r.controller.matched),
        *std::max_element(r.max_abs_dq.begin(), r.max_abs_dq.end()),
        *std::max_element(r.max_abs_dwrench.begin(), r.max_abs_dwrench.end()), out.c_str());
    if (plot) {
      const std::string cmd = "/usr/bin/python3 '" PENDANT_REPLAY_PLOT_SCRIPT "' '" + out + "'";
      if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "pendant-replay: plotting failed\n");
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pendant-replay: %s\n", e.what());
    return 2;
  }
}
