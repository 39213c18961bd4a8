// pendant-offline: the closed loop of issue 3 section 5, written to DIR/summary.json,
// DIR/timeseries.csv and, with --plot, PNG figures drawn by plot_offline.py (/usr/bin/python3).
#include "pendant/allocation/allocator.hpp"
#include "pendant/config/config_node.hpp"
#include "pendant/config/number_list.hpp"
#include "pendant/control/control_config.hpp"
#include "pendant/control/controller.hpp"
#include "pendant/control/lqr.hpp"
#include "pendant/estimation/ekf_config.hpp"
#include "pendant/model/model_config.hpp"
#include "pendant/offline/simulation.hpp"
#include "pendant/sensors/sensor_config.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#ifndef PENDANT_OFFLINE_PLOT_SCRIPT
#define PENDANT_OFFLINE_PLOT_SCRIPT "plot_offline.py"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

pendant::model::Vector5d parse_initial(const std::string& text) {
  const auto v = pendant::config::parse_number_list(text, "--initial (q1,q2,q3,q4,q5 rad)", 5);
  return pendant::model::Vector5d(v.data());
}

template <typename V>
json to_json_vector(const V& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

fs::path plot_script() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = exe.parent_path() / "plot_offline.py";
    if (fs::exists(beside)) return beside;
  }
  return PENDANT_OFFLINE_PLOT_SCRIPT;
}

void write_csv(const fs::path& file, const pendant::offline::SimulationResult& r, int rotors,
               bool with_estimate) {
  std::ofstream out(file);
  out << "t_s,q1,q2,q3,q4,q5,qd1,qd2,qd3,qd4,qd5";
  for (const char* w : {"Fx", "Fy", "Fz", "Mx", "My", "Mz"}) out << ",cmd_" << w;
  for (const char* w : {"Fx", "Fy", "Fz", "Mx", "My", "Mz"}) out << ",app_" << w;
  for (int i = 0; i < rotors; ++i) out << ",F" << i + 1;
  out << ",energy_j,energy_hat,reachable";
  if (with_estimate) out << ",qh1,qh2,qh3,qh4,qh5,qdh1,qdh2,qdh3,qdh4,qdh5";
  out << '\n';
  char buf[64];
  auto put = [&](double v) {
    std::snprintf(buf, sizeof buf, ",%.9g", v);
    out << buf;
  };
  for (const auto& s : r.samples) {
    std::snprintf(buf, sizeof buf, "%.6f", s.t_s);
    out << buf;
    for (int i = 0; i < 10; ++i) put(s.x(i));
    for (int i = 0; i < 6; ++i) put(s.commanded_wrench(i));
    for (int i = 0; i < 6; ++i) put(s.applied_wrench(i));
    for (int i = 0; i < rotors; ++i) put(s.thrust_n(i));
    put(s.mechanical_energy_j);
    put(s.energy_hat);
    out << ',' << (s.reachable ? 1 : 0);
    if (with_estimate) {
      for (int i = 0; i < 10; ++i) put(s.x_hat(i));
    }
    out << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pendant-offline: nonlinear pendulum + controller + bounded allocation, offline"};
  std::string platform_name, controller_name, initial_text, config_file, out_dir;
  std::string estimator = "truth";
  std::string controller_platform_name;
  std::string python = "/usr/bin/python3";
  double duration = 15.0;
  bool plot = false;
  app.add_option("--platform", platform_name, "od | pt | ma")
      ->required()
      ->check(CLI::IsMember({"od", "pt", "ma"}));
  app.add_option("--controller", controller_name, "lqr | pdplus")
      ->required()
      ->check(CLI::IsMember({"lqr", "pdplus"}));
  app.add_option("--duration", duration, "simulated time, s")->check(CLI::PositiveNumber);
  app.add_option("--initial", initial_text,
                 "initial joint angles q1,q2,q3,q4,q5 (rad); default the paper's 0.15,0.2,0.2,0,0");
  app.add_option("--config", config_file,
                 "YAML with model:, control:, allocation:, simulation: sections")
      ->check(CLI::ExistingFile);
  app.add_option(
         "--controller-platform", controller_platform_name,
         "design the controller for this platform's wrench space (default --platform); e.g. od "
         "rotors driven by the 3D [Fx, Fy, Mz] law of pt")
      ->check(CLI::IsMember({"od", "pt", "ma"}));
  app.add_option("--out", out_dir, "output directory")->required();
  app.add_flag("--plot", plot, "draw PNG figures with matplotlib");
  app.add_option("--estimator", estimator, "truth (controller sees the true state) | ekf")
      ->check(CLI::IsMember({"truth", "ekf"}));
  app.add_option("--python", python, "Python with matplotlib for --plot");
  std::uint64_t seed = 1;
  app.add_option("--seed", seed, "sensor noise seed for --estimator ekf");
  CLI11_PARSE(app, argc, argv);

  try {
    const auto root = config_file.empty() ? pendant::config::ConfigNode::empty("<defaults>")
                                          : pendant::config::ConfigNode::load_file(config_file);
    root.check_keys({"model", "control", "allocation", "simulation", "estimation", "sensors"});
    const pendant::model::PendulumModel model(
        pendant::model::load_pendulum_params(root.child("model")));
    const pendant::control::ControlParams control_params =
        pendant::control::load_control_params(root.child("control"));
    const auto alloc_node = root.child("allocation");
    alloc_node.check_keys({"max_thrust_n"});
    const double max_thrust =
        alloc_node.get_positive("max_thrust_n", pendant::motor::kDefaultMaxThrustN);
    pendant::offline::SimulationSettings settings;
    const auto sim_node = root.child("simulation");
    sim_node.check_keys({"dt_control_s", "dt_physics_s", "settle_threshold_rad"});
    settings.dt_control_s = sim_node.get_positive("dt_control_s", settings.dt_control_s);
    settings.dt_physics_s = sim_node.get_positive("dt_physics_s", settings.dt_physics_s);
    settings.settle_threshold_rad =
        sim_node.get_positive("settle_threshold_rad", settings.settle_threshold_rad);
    settings.duration_s = duration;
    if (!initial_text.empty()) settings.initial_q = parse_initial(initial_text);

    const auto kind = *pendant::model::parse_platform(platform_name);
    const auto geometry = pendant::allocation::make_geometry(kind, max_thrust);
    if (controller_platform_name.empty()) controller_platform_name = platform_name;
    const auto controller_kind = *pendant::model::parse_platform(controller_platform_name);
    if (pendant::model::actuated_dimension(controller_kind) >
        pendant::model::actuated_dimension(kind)) {
      throw std::invalid_argument("--controller-platform: " + controller_platform_name +
                                  ": needs wrench axes the " + platform_name +
                                  " rotors cannot produce");
    }
    auto controller =
        pendant::control::make_controller(controller_name, controller_kind, model, control_params);

    // Linear analysis at the hanging equilibrium, for the wrench space the controller uses.
    const auto lin = pendant::control::linearize(model, controller_kind);
    const auto modes = pendant::control::open_loop_mode_frequencies_hz(lin.A);
    const auto ctrb = pendant::control::controllability(lin.A, lin.B);
    const auto eigenvalues = pendant::offline::closed_loop_eigenvalues(model, *controller);

    std::optional<pendant::estimation::SimulatedEstimator> ekf;
    if (estimator == "ekf") {
      ekf.emplace(model, pendant::estimation::load_ekf_params(root.child("estimation")),
                  pendant::sensors::load_sensor_params(root.child("sensors")), seed);
    }

    const auto wall0 = std::chrono::steady_clock::now();
    const auto result =
        pendant::offline::simulate(model, geometry, *controller, settings, ekf ? &*ekf : nullptr);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    const fs::path dir(out_dir);
    fs::create_directories(dir);
    const int rotors = static_cast<int>(geometry.body.cols());
    write_csv(dir / "timeseries.csv", result, rotors, ekf.has_value());

    json s;
    s["platform"] = platform_name;
    s["controller"] = controller_name;
    s["controller_platform"] = controller_platform_name;
    s["estimator"] = estimator;
    if (result.estimation_rms) {
      s["estimation_rms"] = to_json_vector(result.estimation_rms->head<5>());
      s["estimation_rms_qdot"] = to_json_vector(result.estimation_rms->tail<5>());
      s["sensor_seed"] = seed;
    }
    s["duration_s"] = duration;
    s["dt_control_s"] = settings.dt_control_s;
    s["dt_physics_s"] = settings.dt_physics_s;
    s["integrator"] = "rk4 (fixed step), thrusts held over each control period";
    s["initial_q_rad"] = to_json_vector(settings.initial_q);
    s["settle_threshold_rad"] = settings.settle_threshold_rad;
    s["settling_time_s"] = result.settling_time_s ? json(*result.settling_time_s) : json(nullptr);
    s["max_abs_q_rad"] = to_json_vector(result.max_abs_q_rad);
    s["iae_q"] = to_json_vector(result.iae_q);
    s["energy_hat"] = result.energy_hat;
    s["energy_hat_motor_model"] =
        "sum_k sum_i F_i * pwm_i * dt_control, pwm_i = normalised throttle = sqrt(F_i / F_max) "
        "(thrust quadratic in rotor speed, speed proportional to throttle)";
    s["saturated_fraction"] = result.unreachable_fraction;
    s["saturated_fraction_definition"] =
        "share of control samples whose commanded wrench lay outside the thrust box (bounded fit "
        "used)";
    s["rotor_saturation_fraction"] = result.rotor_saturation_fraction;
    s["peak_thrust_n"] = result.peak_thrust_n;
    s["max_thrust_n"] = max_thrust;
    s["rotor_count"] = rotors;
    s["open_loop_modes_hz"] = modes;
    json eig = json::array();
    for (const auto& e : eigenvalues) eig.push_back({e.real(), e.imag()});
    s["closed_loop_eigenvalues"] = eig;
    s["closed_loop_eigenvalues_source"] =
        "eig(df/dx + df/du * d(step)/dx) at the origin, from the controller actually used";
    s["controllability_rank"] = ctrb.kalman_rank;
    s["controllability_pbh_margin"] = ctrb.pbh_min_relative_margin;
    s["controllable"] = ctrb.controllable();
    s["nonfinite_wrench_count"] = result.nonfinite_wrench_count;
    s["nonfinite_state_count"] = result.nonfinite_state_count;
    json status;
    for (int i = 0; i < 5; ++i) {
      status[std::string(
          pendant::allocation::to_string(static_cast<pendant::allocation::AllocationStatus>(i)))] =
          result.allocation_status_counts[i];
    }
    s["allocation_status_counts"] = status;
    const auto& last = result.samples.back();
    s["final_q_rad"] = to_json_vector(last.x.head<5>());
    s["mechanical_energy_initial_j"] = result.samples.front().mechanical_energy_j;
    s["mechanical_energy_final_j"] = last.mechanical_energy_j;
    s["samples"] = result.samples.size();
    s["wall_time_s"] = wall_s;
    std::ofstream(dir / "summary.json") << s.dump(2) << "\n";

    if (plot) {
      const std::string cmd =
          "'" + python + "' '" + plot_script().string() + "' '" + dir.string() + "'";
      if (std::system(cmd.c_str()) != 0) {
        std::cerr << "pendant-offline: plotting failed: " << cmd << "\n";
        return 3;
      }
    }
    std::printf("%s/%s: settling %s s, E-hat %.3f, peak %.2f N, wall %.3f s -> %s\n",
                platform_name.c_str(), controller_name.c_str(),
                result.settling_time_s ? std::to_string(*result.settling_time_s).c_str() : "never",
                result.energy_hat, result.peak_thrust_n, wall_s, dir.string().c_str());
    return result.nonfinite_state_count == 0 ? 0 : 4;
  } catch (const std::exception& e) {
    std::cerr << "pendant-offline: " << e.what() << "\n";
    return 2;
  }
}
