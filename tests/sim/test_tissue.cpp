#include <catch2/catch.hpp>

#include <cmath>

#include "remedi/scenarios/arm_params_yaml.hpp"
#include "remedi/scenarios/params_yaml.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "remedi/sim/tissue.hpp"
#include "support/ik_solve.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;

namespace {

// Top of the abdomen ellipsoid at rest, from the MJCF: patient body at (0.62, 0, -0.17),
// abdomen geom at (0, 0.2, 0) with semi-axes (0.17, 0.2, 0.2).
const Vector3d kAbdomenTop(0.62, 0.2, 0.03);

struct Rig {
  RobotModel model = RobotModel::fromUrdfFile(test::projectPath("models/remedi_arm.urdf"));
  sim::Plant plant{test::projectPath("models/remedi_scene.xml")};
  sim::PlantParams plant_params = scenarios::loadPlantParams(
      scenarios::loadYamlFile(test::projectPath("models/plant.yaml")), "plant.yaml");
  FirmwareParams firmware = scenarios::loadFirmwareParams(
      scenarios::loadYamlFile(test::projectPath("models/firmware.yaml")), "firmware.yaml", model,
      plant_params);
  Vector7d q_init = scenarios::loadArmParams(test::projectPath("models/arm_params.yaml")).q_init;
};

}  // namespace

TEST_CASE_METHOD(test::MujocoTest, "Skin distance is exact on the ellipsoid's axis") {
  Rig rig;
  sim::PatientParams patient;
  patient.breathing_amplitude = 0.0;
  sim::TissueContact tissue(rig.plant, patient);
  Vector3d n;
  CHECK(tissue.signedDistance(0, kAbdomenTop + Vector3d(0, 0, 0.05), 0.0, n) ==
        Approx(0.05).margin(1e-12));
  CHECK((n - Vector3d::UnitZ()).norm() < 1e-12);
  CHECK(tissue.signedDistance(0, kAbdomenTop - Vector3d(0, 0, 0.012), 0.0, n) ==
        Approx(-0.012).margin(1e-12));
  // On the side (x axis of the ellipsoid) the normal points sideways.
  CHECK(tissue.signedDistance(0, Vector3d(0.62 - 0.17 - 0.01, 0.2, -0.17), 0.0, n) ==
        Approx(0.01).margin(1e-12));
  CHECK((n + Vector3d::UnitX()).norm() < 1e-12);
}

TEST_CASE_METHOD(test::MujocoTest, "Breathing raises the skin by its amplitude at the set rate") {
  Rig rig;
  sim::PatientParams patient;
  patient.breathing_amplitude = 0.004;
  patient.breathing_rate = 0.25;
  sim::TissueContact tissue(rig.plant, patient);
  Vector3d n;
  // Inhaled at half a period (2 s): the top is 4 mm higher.
  CHECK(tissue.signedDistance(0, kAbdomenTop, 2.0, n) == Approx(-0.004).margin(1e-12));
  CHECK(tissue.signedDistance(0, kAbdomenTop, 4.0, n) == Approx(0.0).margin(1e-12));
  // The rendered geom follows.
  rig.plant.reset(rig.q_init);
  for (int k = 0; k < 2000; ++k) rig.plant.step();
  const int abdomen = rig.plant.id(mjOBJ_GEOM, "abdomen");
  CHECK(rig.plant.model()->geom_size[3 * abdomen + 2] == Approx(0.2 + 0.004).margin(1e-5));
}

TEST_CASE_METHOD(test::MujocoTest, "Quasi-static pressing follows the tissue law within 2%") {
  Rig rig;
  sim::PatientParams patient;
  patient.breathing_amplitude = 0.0;
  sim::TissueContact tissue(rig.plant, patient);
  sim::SimJointsController board(rig.plant, rig.model, rig.firmware, rig.plant_params, 1);
  REQUIRE(board.configure() == hal::HalStatus::kOk);
  REQUIRE(board.activate() == hal::HalStatus::kOk);

  bool ok = false;
  const Vector7d q_above = test::solveTipPose(
      rig.model, rig.q_init, kAbdomenTop + Vector3d(0, 0, 0.01), test::probeDown(), &ok);
  REQUIRE(ok);
  board.reset(q_above, true);
  hal::JointsState state;
  hal::JointsCommand cmd;
  cmd.c_js = JointSpaceCommand::kTrack;
  cmd.q_sd = q_above;
  int checked = 0;
  for (double target_depth : {0.005, 0.010, 0.015, 0.020, 0.025}) {
    const Vector7d q_target = test::solveTipPose(
        rig.model, q_above, kAbdomenTop - Vector3d(0, 0, target_depth), test::probeDown(), &ok);
    REQUIRE(ok);
    // Move there slowly (2 s), then settle (1 s).
    const Vector7d q_start = cmd.q_sd;
    for (int k = 0; k < 3000; ++k) {
      const double s = std::min(1.0, k / 2000.0);
      cmd.q_sd = q_start + (q_target - q_start) * (3 * s * s - 2 * s * s * s);
      board.read(state);
      ++cmd.sequence;
      board.write(cmd);
    }
    const sim::ContactTruth& c = tissue.truth();
    REQUIRE(c.in_contact);
    // Independent oracle: indentation from the tip's height under the ellipsoid's top.
    const double depth = kAbdomenTop.z() - rig.plant.X_S0_P().translation().z();
    const double law = patient.abdomen.stiffness * std::pow(depth, patient.abdomen.exponent);
    INFO("target " << target_depth << " m, depth " << depth << " m, force " << c.f_S0.transpose()
                   << " N, law " << law << " N");
    CHECK(c.f_S0.z() == Approx(law).epsilon(0.02));
    CHECK(std::abs(c.indentation - depth) < 1e-5);
    // At rest the gel friction carries no load: the force is along the normal.
    CHECK(c.f_S0.head<2>().norm() < 0.02 * law);
    ++checked;
  }
  CHECK(checked == 5);
  // The probe never touches the patient through MuJoCo's rigid contacts.
  const mjModel* m = rig.plant.model();
  const int probe = rig.plant.id(mjOBJ_BODY, "probe");
  for (int i = 0; i < rig.plant.data()->ncon; ++i) {
    const mjContact& con = rig.plant.data()->contact[i];
    CHECK(m->geom_bodyid[con.geom1] != probe);
    CHECK(m->geom_bodyid[con.geom2] != probe);
  }
  requireNoWarnings(rig.plant);
}

TEST_CASE_METHOD(test::MujocoTest, "Default tissue: about 10 N at 10-20 mm on the abdomen") {
  sim::PatientParams patient;
  Rig rig;
  sim::TissueContact tissue(rig.plant, patient);
  CHECK(tissue.normalForce(0, 0.010, 0.0) > 5.0);
  CHECK(tissue.normalForce(0, 0.020, 0.0) < 20.0);
  // The chest is stiffer at every depth, and nothing pulls the probe in.
  for (double d : {0.002, 0.005, 0.01, 0.02}) {
    CHECK(tissue.normalForce(1, d, 0.0) > tissue.normalForce(0, d, 0.0));
  }
  CHECK(tissue.normalForce(0, 0.01, -10.0) == 0.0);
  CHECK(tissue.normalForce(0, -0.01, 0.0) == 0.0);
}

TEST_CASE_METHOD(test::MujocoTest, "Each named skin region has its own tissue law") {
  // Two regions with tissues of different exponents: F = k d^n for each, by name.
  sim::PatientParams patient;
  patient.abdomen = {4000.0, 1.5, 0.0, 0.1};
  patient.chest = {30000.0, 2.0, 0.0, 0.1};
  Rig rig;
  sim::TissueContact tissue(rig.plant, patient);
  const double d = 0.01;  // [m]
  CHECK(tissue.normalForce(sim::skin_region::kAbdomen, d, 0.0) ==
        Approx(4000.0 * std::pow(d, 1.5)));
  CHECK(tissue.normalForce(sim::skin_region::kChest, d, 0.0) == Approx(30000.0 * d * d));
  CHECK(sim::skin_region::kCount == 2);
}

TEST_CASE("models/patient.yaml loads - bad tissue values are rejected with the key") {
  const auto tree = scenarios::loadYamlFile(test::projectPath("models/patient.yaml"));
  const sim::PatientParams p = scenarios::loadPatientParams(tree, "patient.yaml");
  CHECK(p.abdomen.stiffness == 5443.0);
  CHECK(p.chest.stiffness > p.abdomen.stiffness);
  CHECK(p.breathing_rate == 0.25);
  YAML::Node bad = YAML::Clone(tree);
  bad["abdomen"]["exponent"] = 7;
  CHECK_THROWS_WITH(
      scenarios::loadPatientParams(bad, "p.yaml"),
      Catch::Matchers::Contains("abdomen.exponent") && Catch::Matchers::Contains("[1, 3]"));
  YAML::Node unknown = YAML::Clone(tree);
  unknown["liver"] = 1;
  CHECK_THROWS_WITH(scenarios::loadPatientParams(unknown, "p.yaml"),
                    Catch::Matchers::Contains("liver") && Catch::Matchers::Contains("unknown key"));
}

// Where the abdomen and chest ellipsoids meet, the deepest one changes as the tip slides
// across: the indentation (depth under their union) is continuous there, and so must be the
// force. Oracle: the tissue law at the deepest indentation the geometry allows along the
// path, with room for the Hunt-Crossley damping of a slow slide; restarting the
// indentation rate at the switch gave a one-tick spike of hundreds of N.
TEST_CASE_METHOD(test::MujocoTest, "Sliding across the abdomen-chest crease: no force spike") {
  Rig rig;
  sim::PatientParams patient;
  patient.breathing_amplitude = 0.0;
  sim::TissueContact tissue(rig.plant, patient);
  sim::SimJointsController board(rig.plant, rig.model, rig.firmware, rig.plant_params, 1);
  REQUIRE(board.configure() == hal::HalStatus::kOk);
  REQUIRE(board.activate() == hal::HalStatus::kOk);

  // Skin height over the centre line x = 0.62 m, from the MJCF: patient at z = -0.17 m,
  // abdomen centred at y = 0.2 (semi-axes y 0.2, z 0.2), chest at y = -0.15 (0.2, 0.22).
  auto skin_z = [](double y) {
    auto top = [](double yc, double ay, double az, double yy) {
      const double u = (yy - yc) / ay;
      return u * u >= 1.0 ? -1.0 : -0.17 + az * std::sqrt(1.0 - u * u);
    };
    return std::max(top(0.2, 0.2, 0.2, y), top(-0.15, 0.2, 0.22, y));
  };
  const double depth = 0.006;  // below the union's top, along z [m]
  auto target = [&](double y) { return Vector3d(0.62, y, skin_z(y) - depth); };
  bool ok = false;
  const double y0 = 0.08, y1 = -0.03;  // the crease is near y = 0.03 m
  Vector7d q = test::solveTipPose(rig.model, rig.q_init, target(y0) + Vector3d(0, 0, 0.02),
                                  test::probeDown(), &ok);
  REQUIRE(ok);
  board.reset(q, true);
  hal::JointsState state;
  hal::JointsCommand cmd;
  cmd.c_js = JointSpaceCommand::kTrack;
  cmd.q_sd = q;
  auto run = [&](const Vector7d& q_to, int ticks) {
    const Vector7d q_from = cmd.q_sd;
    for (int k = 1; k <= ticks; ++k) {
      const double s = static_cast<double>(k) / ticks;
      cmd.q_sd = q_from + (q_to - q_from) * (3 * s * s - 2 * s * s * s);
      board.read(state);
      ++cmd.sequence;
      board.write(cmd);
    }
  };
  run(test::solveTipPose(rig.model, q, target(y0), test::probeDown(), &ok), 1500);
  REQUIRE(ok);
  double f_max = 0.0, indent_max = 0.0;
  double excess_max = -1.0;  // normal force beyond law + damping bound [N], < 0 = within
  int regions_seen = 0;
  int last_region = -1;
  const int steps = 110;  // 1 mm a step, 20 ms each: a 5 cm/s slide
  for (int i = 1; i <= steps; ++i) {
    const double y = y0 + (y1 - y0) * i / steps;
    q = test::solveTipPose(rig.model, cmd.q_sd, target(y), test::probeDown(), &ok);
    REQUIRE(ok);
    const Vector7d q_from = cmd.q_sd;
    for (int k = 1; k <= 20; ++k) {
      cmd.q_sd = q_from + (q - q_from) * (k / 20.0);
      board.read(state);
      ++cmd.sequence;
      board.write(cmd);
      const sim::ContactTruth& c = tissue.truth();
      if (c.in_contact && c.region != last_region) {
        ++regions_seen;
        last_region = c.region;
      }
      f_max = std::max(f_max, c.f_S0.norm());
      indent_max = std::max(indent_max, c.indentation);
      if (c.in_contact) {
        // The normal force is the region's law plus Hunt-Crossley damping at the rate the
        // slide can indent: well under 0.2 m/s here (1 mm steps of 20 ms).
        const sim::TissueParams& tp = c.region == 0 ? patient.abdomen : patient.chest;
        const double dn = std::pow(c.indentation, tp.exponent);
        const double excess = std::abs(c.f_S0.dot(c.normal_S0) - tp.stiffness * dn);
        excess_max = std::max(excess_max, excess - (tp.damping * dn * 0.2 + 0.05));
      }
    }
  }
  const double law =
      std::max(patient.abdomen.stiffness * std::pow(indent_max, patient.abdomen.exponent),
               patient.chest.stiffness * std::pow(indent_max, patient.chest.exponent));
  INFO("max force " << f_max << " N, max indentation " << indent_max << " m, law " << law
                    << " N, regions entered " << regions_seen << ", excess " << excess_max << " N");
  CHECK(regions_seen >= 2);   // the slide did cross from one ellipsoid to the other
  CHECK(indent_max < 0.015);  // and stayed shallow
  CHECK(f_max < 1.5 * law + 1.0);
  CHECK(excess_max < 0.0);
  requireNoWarnings(rig.plant);
}
