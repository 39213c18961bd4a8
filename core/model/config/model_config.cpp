#include "pendant/model/model_config.hpp"

namespace pendant::model {

PendulumParams load_pendulum_params(const config::ConfigNode& node) {
  node.check_keys({"link1_m", "link2_m", "mass_kg", "inertia_kgm2", "gravity_mps2"});
  PendulumParams p;
  p.link1_m = node.get_positive("link1_m", p.link1_m);
  p.link2_m = node.get_positive("link2_m", p.link2_m);
  p.mass_kg = node.get_positive("mass_kg", p.mass_kg);
  p.gravity_mps2 = node.get_positive("gravity_mps2", p.gravity_mps2);
  const auto inertia =
      node.get_vector("inertia_kgm2", {p.inertia_kgm2(0), p.inertia_kgm2(1), p.inertia_kgm2(2)}, 3);
  p.inertia_kgm2 = Vector3d(inertia[0], inertia[1], inertia[2]);
  if (const std::string error = validate(p); !error.empty()) {
    // validate() reports "field: value: reason"; prefix file and section.
    throw config::ConfigError(node.source() + ": " +
                              (node.path().empty() ? "" : node.path() + ".") + error);
  }
  return p;
}

}  // namespace pendant::model
