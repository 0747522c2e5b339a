// Issue 18's `world` events on the simulated plant (scenarios/runner_world.hpp): each hidden
// difference against an oracle of its own: the payload's weight (m g rotated into the F/T
// frame), MuJoCo's contacts of the obstacle with the named link's geoms, the friction in the
// plant's model and the torque it takes to move the joint, the encoder count against the
// plant's true angle and the encoder resolution of models/plant.yaml.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>

#include "remedi/scenarios/arm_params_yaml.hpp"
#include "remedi/scenarios/params_yaml.hpp"
#include "remedi/scenarios/runner_world.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;
using hal::HalStatus;

namespace {

scenarios::Scenario loadShadow(const std::string& name) {
  scenarios::LoadOptions opt;
  opt.root = REMEDI_TEST_ROOT;
  return scenarios::loadScenario(test::projectPath("scenarios/" + name), opt);
}

const scenarios::WorldEvent& worldEventOf(const scenarios::Scenario& sc) {
  for (const scenarios::TimedEvent& te : sc.timeline) {
    if (const auto* w = std::get_if<scenarios::WorldEvent>(&te.action)) return *w;
  }
  FAIL("no world event in " << sc.name);
  throw 0;
}

// The scenario's arm, holding q_init (homed, tracking), with its world side.
struct WorldRig {
  explicit WorldRig(const scenarios::Scenario& scenario)
      : sc(scenario),
        plant(scenarios::makeScenePlant(sc)),
        board(plant, *sc.model, sc.firmware, sc.plant, sc.seed),
        world(board) {
    board.reset(sc.q_init, true);
    REQUIRE(board.configure() == HalStatus::kOk);
    REQUIRE(board.activate() == HalStatus::kOk);
    command.c_js = JointSpaceCommand::kTrack;
    command.q_sd = sc.q_init;
  }
  void tick() {
    REQUIRE(board.read(state) == HalStatus::kOk);
    ++command.sequence;
    REQUIRE(board.write(command) == HalStatus::kOk);
  }
  // The F/T force the board reads, averaged over `ticks` ticks [N], F/T frame.
  Vector3d meanForce(int ticks) {
    Vector3d sum = Vector3d::Zero();
    for (int k = 0; k < ticks; ++k) {
      tick();
      sum += state.ft.wrench_ft.head<3>();
    }
    return sum / ticks;
  }
  scenarios::Scenario sc;
  sim::Plant plant;
  sim::SimJointsController board;
  scenarios::WorldSide world;
  hal::JointsState state;
  hal::JointsCommand command;
};

// Contacts of geom `g` with geoms of body `body` in the plant's last step; the deepest
// penetration among them (MuJoCo's contact distance, < 0 inside) in `deepest`.
int contactsWithBody(const sim::Plant& plant, int g, int body, double* deepest = nullptr) {
  const mjModel* m = plant.model();
  const mjData* d = plant.data();
  int n = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const int other = c.geom1 == g ? c.geom2 : c.geom2 == g ? c.geom1 : -1;
    if (other < 0 || (body >= 0 && m->geom_bodyid[other] != body)) continue;
    ++n;
    if (deepest) *deepest = std::min(*deepest, c.dist);
  }
  return n;
}

}  // namespace

TEST_CASE("world payload: the F/T reading changes by the payload's weight, m g in the F/T frame") {
  const scenarios::Scenario sc = loadShadow("shadow_payload.yaml");
  const scenarios::WorldEvent& e = worldEventOf(sc);
  REQUIRE(e.type == scenarios::WorldType::kPayload);
  REQUIRE(e.mass == Approx(0.5));
  WorldRig rig(sc);
  rig.meanForce(500);  // settle
  const Vector3d before = rig.meanForce(300);
  rig.world.apply(e);
  rig.meanForce(500);  // the arm sags back to q_init under the new load
  const Vector3d after = rig.meanForce(300);
  // The sensor reads the wrench it exerts on what hangs below it: at rest, minus the weight
  // (plant.hpp, checked in test_plant.cpp): -m g_S0, rotated into the F/T frame.
  const Vector3d g_S0(rig.plant.model()->opt.gravity[0], rig.plant.model()->opt.gravity[1],
                      rig.plant.model()->opt.gravity[2]);
  const Matrix3d R_S0_ft = rig.plant.X_S0_ft().linear();
  const Vector3d expected = -e.mass * (R_S0_ft.transpose() * g_S0);
  INFO("change " << (after - before).transpose() << ", expected " << expected.transpose());
  // Noise 0.05 N per sample, 300 samples: 3 mN on each mean; the arm's pose is held.
  CHECK((after - before - expected).norm() < 0.03);
  CHECK(expected.norm() == Approx(0.5 * 9.81).epsilon(0.01));
  // The model's mass of the probe body grew by the payload.
  const int probe = rig.plant.id(mjOBJ_BODY, "probe");
  CHECK(rig.plant.model()->body_mass[probe] == Approx(0.35 + 0.5));
}

TEST_CASE("world payload: after a tool event it adds to the new probe (mass and centre)") {
  const scenarios::Scenario sc = loadShadow("shadow_payload.yaml");
  WorldRig rig(sc);
  rig.world.setTool(0.6, Vector3d(0.0, 0.0, 0.08));
  scenarios::WorldEvent e = worldEventOf(sc);
  e.com = Vector3d(0.0, 0.0, 0.02);
  rig.world.apply(e);
  const mjModel* m = rig.plant.model();
  const int probe = rig.plant.id(mjOBJ_BODY, "probe");
  CHECK(m->body_mass[probe] == Approx(1.1));
  // The centre of mass of two point-like parts: (0.6 x 0.08 + 0.5 x 0.02) / 1.1.
  CHECK(m->body_ipos[3 * probe + 2] == Approx((0.6 * 0.08 + 0.5 * 0.02) / 1.1));
}

TEST_CASE(
    "world obstacle: parked without contact before its event, then in contact with the "
    "named link's geoms") {
  scenarios::Scenario sc = loadShadow("shadow_collision.yaml");
  const scenarios::WorldEvent& e0 = worldEventOf(sc);
  REQUIRE(e0.type == scenarios::WorldType::kObstacle);
  WorldRig rig(sc);
  const int g = rig.plant.id(mjOBJ_GEOM, "world_obstacle0");
  const mjModel* m = rig.plant.model();
  // Collides with the arm (contype 2) and the probe (contype 4).
  CHECK((m->geom_conaffinity[g] & 2) != 0);
  CHECK((m->geom_conaffinity[g] & 4) != 0);
  for (int k = 0; k < 200; ++k) {
    rig.tick();
    REQUIRE(contactsWithBody(rig.plant, g, -1) == 0);
  }
  // The obstacle where the named link is now: its centre on the link's joint cylinder, so
  // MuJoCo must find the pair (unless the contact gate pruned it).
  const int link = rig.plant.id(mjOBJ_BODY, "link" + std::to_string(static_cast<int>(e0.link)));
  scenarios::WorldEvent e = e0;
  for (int i = 0; i < 3; ++i) e.position[i] = rig.plant.data()->xpos[3 * link + i];
  rig.world.apply(e);
  int hits = 0;
  for (int k = 0; k < 3; ++k) {
    rig.tick();
    hits += contactsWithBody(rig.plant, g, link);
  }
  CHECK(hits > 0);
  CHECK(rig.plant.contactGate().active());  // the gate runs, and lets the pair through
}

TEST_CASE("world obstacle: links 1 and 2 collide in a scene with obstacles") {
  const scenarios::Scenario sc = loadShadow("shadow_collision.yaml");
  const sim::Plant plant = scenarios::makeScenePlant(sc);
  const mjModel* m = plant.model();
  for (const char* name : {"link1", "link2"}) {
    const int body = plant.id(mjOBJ_BODY, name);
    int colliding = 0;
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] == body && m->geom_contype[g] != 0) ++colliding;
    }
    INFO(name);
    CHECK(colliding > 0);
  }
}

TEST_CASE(
    "world friction: the plant's dry friction and damping of the joint scale, through "
    "brake cycles, and it takes that much more torque to move it") {
  const scenarios::Scenario sc = loadShadow("shadow_friction.yaml");
  const scenarios::WorldEvent& e = worldEventOf(sc);
  REQUIRE(e.type == scenarios::WorldType::kFriction);
  // The MJCF's values, from a plant of the plain scene.
  const sim::Plant nominal(sc.scene_path);
  const int dof = nominal.model()->jnt_dofadr[nominal.id(mjOBJ_JOINT, "joint1")];
  const double f0 = nominal.model()->dof_frictionloss[dof];
  const double d0 = nominal.model()->dof_damping[dof];
  REQUIRE(f0 > 0.0);
  REQUIRE(d0 > 0.0);

  // Joint 1 at a constant 0.2 rad/s for 1.5 s: the mean drive torque over the last 0.7 s.
  const auto meanTorque = [&](bool scaled) {
    WorldRig rig(sc);
    if (scaled) rig.world.apply(e);
    rig.command.features = features::kGravityCompensation;  // the loop pays the friction
    double sum = 0.0;
    int n = 0;
    const double v = 0.2;
    for (int k = 0; k < 1500; ++k) {
      rig.command.q_sd[0] = sc.q_init[0] + v * 0.001 * k;
      rig.command.dq_ff[0] = v;
      rig.tick();
      if (k >= 800) {
        sum += rig.board.appliedTorque()[0];
        ++n;
      }
    }
    if (scaled) {
      const mjModel* m = rig.plant.model();
      CHECK(m->dof_frictionloss[dof] == Approx(e.scale * f0));
      CHECK(m->dof_damping[dof] == Approx(e.scale * d0));
      rig.plant.setBrake(0, true, 150.0);
      rig.plant.setBrake(0, false, 150.0);
      CHECK(m->dof_frictionloss[dof] == Approx(e.scale * f0));
      CHECK(m->dof_damping[dof] == Approx(e.scale * d0));
    }
    return sum / n;
  };
  const double tau_nominal = meanTorque(false);
  const double tau_scaled = meanTorque(true);
  // Sliding at v, the joint's friction is f + d v; scaled, (scale - 1)(f + d v) more.
  const double expected = (e.scale - 1.0) * (f0 + d0 * 0.2);
  INFO("nominal " << tau_nominal << " N m, scaled " << tau_scaled << " N m, expected +"
                  << expected);
  CHECK(tau_scaled - tau_nominal == Approx(expected).epsilon(0.15));
}

TEST_CASE(
    "world encoder_slip: q_s minus the true angle changes by counts / resolution at t, "
    "and the arm does not move") {
  const scenarios::Scenario sc = loadShadow("shadow_encoder_slip.yaml");
  const scenarios::WorldEvent& e = worldEventOf(sc);
  REQUIRE(e.type == scenarios::WorldType::kEncoderSlip);
  const int j = e.joint;
  // The resolution from models/plant.yaml: gear x 4 edges per line x lines per motor turn.
  const sim::PlantParams params = scenarios::loadPlantParams(
      scenarios::loadYamlFile(test::projectPath("models/plant.yaml")), "plant.yaml");
  const double counts_per_rad = params.gear_ratio[static_cast<std::size_t>(j)] * 4.0 *
                                params.encoder_lines / (2.0 * std::numbers::pi);
  WorldRig rig(sc);
  for (int k = 0; k < 300; ++k) rig.tick();
  // The encoder reading of the period just run against the plant's angle after it.
  const auto offset = [&] {
    rig.tick();
    REQUIRE(rig.board.read(rig.state) == HalStatus::kOk);
    return rig.state.q_s[j] - rig.plant.q()[j];
  };
  const double before = offset();
  const Vector7d q_true = rig.plant.q();
  rig.world.apply(e);
  CHECK(rig.plant.q() == q_true);  // the slip moves nothing
  const double at = offset();      // the next period's sample
  // Quantisation: each reading is within one count of the true angle.
  const double expected = e.counts / counts_per_rad;
  INFO("before " << before << ", after " << at << ", expected change " << expected);
  CHECK(std::abs(at - before - expected) <= 1.0 / counts_per_rad + 1e-12);
  CHECK(std::abs(expected) > 4.0 / counts_per_rad);
}
