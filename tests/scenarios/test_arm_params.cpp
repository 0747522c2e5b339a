#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "remedi/controller/kinematics.hpp"
#include "remedi/scenarios/arm_params_yaml.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;
using Catch::Matchers::Contains;

namespace {
std::string writeTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}
}  // namespace

TEST_CASE_METHOD(test::MujocoTest, "q_init puts the probe a few cm above the abdomen, at it") {
  const ArmParams params = scenarios::loadArmParams(test::projectPath("models/arm_params.yaml"));
  const RobotModel model = RobotModel::fromUrdfFile(test::projectPath("models/remedi_arm.urdf"));
  for (int i = 0; i < kNumJoints; ++i) {  // well inside the limits
    CHECK(params.q_init[i] - model.limits()[i].lower > 0.5);
    CHECK(model.limits()[i].upper - params.q_init[i] > 0.5);
  }
  KinematicsData data;
  forwardKinematics(model, params.q_init, data);
  // Away from singularities: the smallest singular value of the tip Jacobian.
  Eigen::JacobiSVD<Matrix67d> svd(tipJacobian(data));
  CHECK(svd.singularValues()[5] > 0.1);
  // MuJoCo's ray from the tip along x_P must hit the abdomen 2-8 cm away.
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  plant.reset(params.q_init);
  const Vector3d p = data.X_S0_P.translation();
  const Vector3d x = data.X_S0_P.linear().col(0);
  int geom = -1;
  const mjtByte groups[mjNGROUP] = {1, 1, 1, 1, 1, 1};
  const double distance = mj_ray(plant.model(), plant.data(), p.data(), x.data(), groups, 1,
                                 plant.id(mjOBJ_BODY, "link1"), &geom);
  REQUIRE(geom >= 0);
  CHECK(std::string(mj_id2name(plant.model(), mjOBJ_GEOM, geom)) == "abdomen");
  CHECK(distance > 0.02);
  CHECK(distance < 0.08);
}

TEST_CASE("Arm parameter files are validated with file, line and key") {
  SECTION("unknown key") {
    const auto f = writeTemp("p1.yaml", "q_init_deg: [0,0,0,0,0,0,0]\nq_park: 3\n");
    CHECK_THROWS_WITH(scenarios::loadArmParams(f),
                      Contains("p1.yaml:2: q_park") && Contains("unknown key"));
  }
  SECTION("wrong count") {
    const auto f = writeTemp("p2.yaml", "q_init_deg: [0, 0, 0]\n");
    CHECK_THROWS_WITH(scenarios::loadArmParams(f),
                      Contains("p2.yaml:1: q_init_deg") && Contains("a list of 7 numbers") &&
                          Contains("got a list of 3"));
  }
  SECTION("not a number") {
    const auto f = writeTemp("p3.yaml", "q_init_deg: [0, 0, 0, zero, 0, 0, 0]\n");
    CHECK_THROWS_WITH(scenarios::loadArmParams(f),
                      Contains("q_init_deg[3]") && Contains("got 'zero'"));
  }
  SECTION("missing file") {
    CHECK_THROWS_AS(scenarios::loadArmParams("/nonexistent.yaml"), scenarios::InputError);
  }
  SECTION("syntax error") {
    const auto f = writeTemp("p4.yaml", "q_init_deg: [0, 0\n");
    CHECK_THROWS_WITH(scenarios::loadArmParams(f), Contains("p4.yaml") && Contains("syntax"));
  }
}
