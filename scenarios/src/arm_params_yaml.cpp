#include "remedi/scenarios/arm_params_yaml.hpp"

#include <numbers>

#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {

ArmParams loadArmParams(const std::string& path) {
  const YAML::Node root = loadYamlFile(path);
  if (!root.IsMap()) fail(path, root, "(top level)", "a mapping of parameters", describe(root));
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key != "q_init_deg" && key != "q_park_deg") {
      fail(path, kv.first, key, "one of: q_init_deg, q_park_deg", "unknown key");
    }
  }
  ArmParams params;
  const auto q = readNumbers(path, root["q_init_deg"], "q_init_deg", kNumJoints);
  const auto park = readNumbers(path, root["q_park_deg"], "q_park_deg", kNumJoints);
  for (int i = 0; i < kNumJoints; ++i) {
    params.q_init[i] = q[i] * std::numbers::pi / 180.0;
    params.q_park[i] = park[i] * std::numbers::pi / 180.0;
  }
  return params;
}

ArmParams loadArmParams(const std::string& path, const RobotModel& model) {
  const ArmParams params = loadArmParams(path);
  const YAML::Node root = loadYamlFile(path);
  for (const char* key : {"q_init_deg", "q_park_deg"}) {
    const Vector7d& q = std::string(key) == "q_init_deg" ? params.q_init : params.q_park;
    for (int i = 0; i < kNumJoints; ++i) {
      const auto& lim = model.limits()[i];
      if (q[i] < lim.lower || q[i] > lim.upper) {
        const double deg = 180.0 / std::numbers::pi;
        fail(path, root[key][i], std::string(key) + "[" + std::to_string(i) + "]",
             "an angle within joint " + std::to_string(i + 1) + "'s limits [" +
                 std::to_string(lim.lower * deg) + ", " + std::to_string(lim.upper * deg) + "] deg",
             describe(root[key][i]));
      }
    }
  }
  return params;
}

}  // namespace remedi::scenarios
