// remedi fk / remedi gravity: the arm model at one configuration, from the controller's URDF
// model or (--plant) from MuJoCo on the MJCF, printed as JSON.
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "remedi/controller/kinematics.hpp"
#include "remedi/scenarios/arm_params_yaml.hpp"
#include "remedi/sim/plant.hpp"

namespace remedi::app {
namespace {

struct KinematicsOptions {
  std::vector<std::string> angles;
  bool plant = false;
  bool init = false;
};

// Parses exactly seven finite joint angles [rad], or takes q_init with --init; prints the
// reason and returns false on bad input.
bool parseAngles(const GlobalOptions& global, const KinematicsOptions& opt, Vector7d& q) {
  const std::vector<std::string>& text = opt.angles;
  if (opt.init) {
    if (!text.empty()) {
      std::cerr << "remedi: joint angles: expected none with --init, got " << text.size() << "\n";
      return false;
    }
    q = scenarios::loadArmParams(global.armParams()).q_init;
    return true;
  }
  if (text.size() != kNumJoints) {
    std::cerr << "remedi: joint angles: expected 7 values Q1 ... Q7 in rad, got " << text.size()
              << "\n";
    return false;
  }
  for (int i = 0; i < kNumJoints; ++i) {
    const std::string& s = text[i];
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size()) {
      std::cerr << "remedi: Q" << i + 1 << ": expected a number in rad, got '" << s << "'\n";
      return false;
    }
    if (!std::isfinite(v)) {
      std::cerr << "remedi: Q" << i + 1 << ": expected a finite number in rad, got '" << s
                << "'\n";
      return false;
    }
    q[i] = v;
  }
  return true;
}

void warnOutsideLimits(const RobotModel& model, const Vector7d& q) {
  for (int i = 0; i < kNumJoints; ++i) {
    const auto& lim = model.limits()[i];
    if (q[i] < lim.lower || q[i] > lim.upper) {
      std::cerr << "remedi: warning: Q" << i + 1 << " = " << q[i] << " rad is outside joint "
                << i + 1 << "'s limits [" << lim.lower << ", " << lim.upper << "]\n";
    }
  }
}

nlohmann::json poseJson(const Isometry3d& X) {
  nlohmann::json R = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    R.push_back({X.linear()(r, 0), X.linear()(r, 1), X.linear()(r, 2)});
  }
  const Vector3d& p = X.translation();
  return {{"p", {p.x(), p.y(), p.z()}}, {"R", R}};
}

void addAngles(CLI::App* cmd, KinematicsOptions& opt) {
  cmd->add_option("angles", opt.angles, "seven joint angles Q1 ... Q7 [rad]")
      ->expected(0, -1)
      ->allow_extra_args();
  cmd->add_flag("--plant", opt.plant, "compute with MuJoCo on the MJCF scene, not the URDF model");
  cmd->add_flag("--init", opt.init, "at the init pose q_init of models/arm_params.yaml");
  // Negative angles must reach us as positionals, not as unknown short options.
  cmd->positionals_at_end(false);
}

}  // namespace

void addKinematicsCommands(CLI::App& app, const GlobalOptions& global, Runner& selected) {
  auto fk_opt = std::make_shared<KinematicsOptions>();
  auto* fk = app.add_subcommand("fk", "poses of flange, F/T frame and tip in S0 at Q1..Q7 [rad]");
  addAngles(fk, *fk_opt);
  fk->callback([&global, &selected, fk_opt] {
    selected = [&global, fk_opt]() -> int {
      Vector7d q;
      if (!parseAngles(global, *fk_opt, q)) return kExitInvalidInput;
      const RobotModel model = RobotModel::fromUrdfFile(global.urdf());
      warnOutsideLimits(model, q);
      Isometry3d flange, ft, tip;
      if (fk_opt->plant) {
        sim::Plant plant(global.scene());
        plant.reset(q);
        flange = plant.X_S0_flange();
        ft = plant.X_S0_ft();
        tip = plant.X_S0_P();
      } else {
        KinematicsData data;
        forwardKinematics(model, q, data);
        flange = data.X_S0_flange;
        ft = data.X_S0_ft;
        tip = data.X_S0_P;
      }
      nlohmann::json out = {{"flange", poseJson(flange)}, {"ft", poseJson(ft)},
                            {"tip", poseJson(tip)}};
      std::cout << out.dump() << "\n";
      return kExitOk;
    };
  });

  auto g_opt = std::make_shared<KinematicsOptions>();
  auto* gravity = app.add_subcommand("gravity", "joint torques [N m] holding the arm at Q1..Q7");
  addAngles(gravity, *g_opt);
  gravity->callback([&global, &selected, g_opt] {
    selected = [&global, g_opt]() -> int {
      Vector7d q;
      if (!parseAngles(global, *g_opt, q)) return kExitInvalidInput;
      const RobotModel model = RobotModel::fromUrdfFile(global.urdf());
      warnOutsideLimits(model, q);
      Vector7d tau;
      if (g_opt->plant) {
        sim::Plant plant(global.scene());
        tau = plant.gravityTorque(q);
      } else {
        KinematicsData data;
        forwardKinematics(model, q, data);
        tau = gravityTorque(model, data);
      }
      nlohmann::json out = {{"tau", std::vector<double>(tau.data(), tau.data() + kNumJoints)}};
      std::cout << out.dump() << "\n";
      return kExitOk;
    };
  });
}

}  // namespace remedi::app
