// The collision stage is pruned (links 1 and 2 out of it, sim::ContactGate skipping it where
// nothing can touch) but the physics is MuJoCo's: an arm dropped onto the patient and the bed
// collides with them, and every step equals, bit for bit, MuJoCo's own mj_step of the same
// scene file on its own mjModel/mjData (the oracle), from free fall into resting contact.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "remedi/sim/contact_gate.hpp"
#include "remedi/sim/plant.hpp"
#include "support/alloc_counter.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;
using test::MujocoTest;

namespace {

const std::string kScene = test::projectPath("models/remedi_scene.xml");

// MuJoCo alone: the scene loaded again, stepped by mj_step.
struct Oracle {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  explicit Oracle(const Vector7d& q) {
    char error[1000] = "";
    m = mj_loadXML(kScene.c_str(), nullptr, error, sizeof error);
    REQUIRE(m != nullptr);
    d = mj_makeData(m);
    for (int i = 0; i < 7; ++i) d->qpos[m->jnt_qposadr[i]] = q[i];
    mj_forward(m, d);
  }
  ~Oracle() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
};

bool sameState(const mjModel* m, const mjData* a, const mjData* b) {
  return std::memcmp(a->qpos, b->qpos, sizeof(mjtNum) * m->nq) == 0 &&
         std::memcmp(a->qvel, b->qvel, sizeof(mjtNum) * m->nv) == 0 &&
         std::memcmp(a->qacc, b->qacc, sizeof(mjtNum) * m->nv) == 0;
}

// "body/geom" names of a contact's geoms, the arm's links by body (their geoms are unnamed).
std::string geomName(const mjModel* m, int g) {
  const char* name = mj_id2name(m, mjOBJ_GEOM, g);
  return name ? name : std::string(mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[g]));
}

// The skin breathing hard (1 cm at 2 Hz): the abdomen's height, as sim::TissueContact sets it.
void breathe(mjModel* m, int abdomen, double z0, double t) {
  double* size = m->geom_size + 3 * abdomen;
  size[2] = z0 + 0.005 * (1.0 - std::cos(2.0 * 3.141592653589793 * 2.0 * t));
  m->geom_rbound[abdomen] = std::max({size[0], size[1], size[2]});
}

}  // namespace

TEST_CASE_METHOD(MujocoTest,
                 "An arm dropped onto the patient and the bed collides with them, every step "
                 "equal to MuJoCo's own") {
  struct Drop {
    const char* what;
    Vector7d q;
    std::string a, b;  // a contact between these two must appear
    bool breathing;
  };
  const Vector7d q_init =
      (Vector7d() << -0.279, 0.3316, 0.192, -0.9076, 0.0698, -0.9948, -1.710).finished();
  Vector7d q_chest = q_init, q_bed = q_init, q_probe = q_init;
  q_chest[0] = -0.9;
  q_bed[0] = 0.5;
  q_probe[0] = 0.5;
  q_probe[5] = 0.0;
  const Drop drop =
      GENERATE_COPY(Drop{"link 6 onto the abdomen, breathing", q_init, "link6", "abdomen", true},
                    Drop{"link 6 onto the chest", q_chest, "link6", "chest", false},
                    Drop{"link 6 onto the mattress", q_bed, "link6", "mattress", false},
                    Drop{"the probe onto the mattress", q_probe, "probe_head", "mattress", false});
  INFO(drop.what);

  sim::Plant plant(kScene);
  plant.reset(drop.q);
  Oracle oracle(drop.q);
  const int abdomen = plant.id(mjOBJ_GEOM, "abdomen");
  const double z0 = plant.model()->geom_size[3 * abdomen + 2];
  std::set<std::pair<std::string, std::string>> touched;
  double deepest = 0.0;
  int first_contact = -1;
  // Drives off, brakes released: gravity brings the arm down within half a second.
  for (int k = 0; k < 1500; ++k) {
    if (drop.breathing) {
      breathe(const_cast<mjModel*>(plant.model()), abdomen, z0, plant.time());
      breathe(oracle.m, abdomen, z0, oracle.d->time);
    }
    plant.setJointTorque(Vector7d::Zero());
    plant.step();
    mj_step(oracle.m, oracle.d);
    INFO("step " << k);
    REQUIRE(plant.data()->ncon == oracle.d->ncon);
    REQUIRE(sameState(plant.model(), plant.data(), oracle.d));
    for (int c = 0; c < plant.data()->ncon; ++c) {
      const mjContact& con = plant.data()->contact[c];
      std::string a = geomName(plant.model(), con.geom1), b = geomName(plant.model(), con.geom2);
      touched.insert({a, b});
      touched.insert({b, a});
      deepest = std::min(deepest, con.dist);
      if (first_contact < 0) first_contact = k;
    }
  }
  std::string seen;
  for (const auto& [a, b] : touched) seen += a + "-" + b + " ";
  INFO("contacts: " << seen);
  CHECK(touched.count({drop.a, drop.b}) == 1);
  // A rigid contact holds the link on the surface: MuJoCo's soft contact lets it sink a few
  // centimetres at most under the falling arm's impact, it does not pass through.
  CHECK(deepest > -0.05);
  // The gate skipped the free fall and ran the contact phase.
  const sim::ContactGate& gate = plant.contactGate();
  CHECK(gate.active());
  CHECK(gate.skipped() > 0);
  CHECK(gate.skipped() < gate.steps());
  requireNoWarnings(plant);
}

TEST_CASE_METHOD(MujocoTest, "A skin that rises into a link held still collides with it") {
  // Nothing moves but the abdomen, which grows (20 cm/s) until it meets the F/T sensor (the
  // probe passes through the skin: its contact is the tissue law, not MuJoCo's): the gate has
  // to see static geoms grow, not only the arm move.
  const Vector7d q_init =
      (Vector7d() << -0.279, 0.3316, 0.192, -0.9076, 0.0698, -0.9948, -1.710).finished();
  sim::Plant plant(kScene);
  plant.reset(q_init);
  Oracle oracle(q_init);
  const Vector7d tau = plant.gravityTorque(q_init);
  const int abdomen = plant.id(mjOBJ_GEOM, "abdomen");
  const double z0 = plant.model()->geom_size[3 * abdomen + 2];
  int contact_steps = 0;
  for (int k = 0; k < 2000; ++k) {
    for (mjModel* m : {const_cast<mjModel*>(plant.model()), oracle.m}) {
      double* size = m->geom_size + 3 * abdomen;
      size[2] = z0 + 2e-4 * k;
      m->geom_rbound[abdomen] = std::max({size[0], size[1], size[2]});
    }
    plant.setJointTorque(tau);
    for (int i = 0; i < 7; ++i) oracle.d->ctrl[i] = tau[i];
    plant.step();
    mj_step(oracle.m, oracle.d);
    INFO("step " << k);
    REQUIRE(plant.data()->ncon == oracle.d->ncon);
    REQUIRE(sameState(plant.model(), plant.data(), oracle.d));
    contact_steps += plant.data()->ncon > 0 ? 1 : 0;
  }
  CHECK(contact_steps > 0);
  CHECK(plant.contactGate().skipped() > 0);
  requireNoWarnings(plant);
}

TEST_CASE_METHOD(MujocoTest, "Links 1 and 2 reach nothing that collides, at any joint angles") {
  // They are out of the collision stage (models/remedi_scene.xml). Put them back in, with a
  // 3 cm margin (a contact is reported below that distance) so that a 5 degree grid of
  // joints 1 and 2 over the whole circle misses nothing between its points (link 2 reaches
  // 0.265 m from joint 2: 2.3 cm of arc per 5 degrees; link 1 is symmetric about joint 1),
  // with the skin at its highest breath and beyond (+1 cm).
  Oracle o(Vector7d::Zero());
  mjModel* m = o.m;
  mjData* d = o.d;
  const int link1 = mj_name2id(m, mjOBJ_BODY, "link1"), link2 = mj_name2id(m, mjOBJ_BODY, "link2");
  const int arm_contype = m->geom_contype[mj_name2id(m, mjOBJ_GEOM, "probe_head")] | 2;
  int restored = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != link1 && m->geom_bodyid[g] != link2) continue;
    CHECK(m->geom_contype[g] == 0);
    CHECK(m->geom_conaffinity[g] == 0);
    m->geom_contype[g] = arm_contype;
    m->geom_margin[g] = 0.03;
    ++restored;
  }
  REQUIRE(restored == 4);
  for (const char* skin : {"abdomen", "chest"}) {
    const int g = mj_name2id(m, mjOBJ_GEOM, skin);
    m->geom_size[3 * g + 2] += 0.01;
    m->geom_rbound[g] =
        std::max({m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]});
  }
  int reaching = 0, other_contacts = 0;
  for (int i = 0; i < 72; ++i) {
    for (int j = 0; j < 72; ++j) {
      d->qpos[m->jnt_qposadr[0]] = -3.141592653589793 + i * 5.0 * 3.141592653589793 / 180.0;
      d->qpos[m->jnt_qposadr[1]] = -3.141592653589793 + j * 5.0 * 3.141592653589793 / 180.0;
      mj_kinematics(m, d);
      mj_collision(m, d);
      for (int c = 0; c < d->ncon; ++c) {
        const int b1 = m->geom_bodyid[d->contact[c].geom1],
                  b2 = m->geom_bodyid[d->contact[c].geom2];
        const bool ours = b1 == link1 || b1 == link2 || b2 == link1 || b2 == link2;
        reaching += ours ? 1 : 0;
        other_contacts += ours ? 0 : 1;
      }
    }
  }
  CHECK(reaching == 0);
  CHECK(other_contacts > 0);  // the stretched arm does hit things: the check can see contacts
}

TEST_CASE_METHOD(MujocoTest, "The gated step allocates nothing, renewals included") {
  sim::Plant plant(kScene);
  const Vector7d q_init =
      (Vector7d() << -0.279, 0.3316, 0.192, -0.9076, 0.0698, -0.9948, -1.710).finished();
  plant.reset(q_init);
  plant.setJointTorque(Vector7d::Zero());
  plant.step();
  const std::int64_t renewals = plant.contactGate().renewals();
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 1000; ++k) plant.step();  // the fall: the reference is renewed
    CHECK(counter.count() == 0);
  }
  CHECK(plant.contactGate().renewals() > renewals);
}

TEST_CASE_METHOD(MujocoTest, "A model the gate cannot bound is stepped as it is") {
  const auto path = std::filesystem::temp_directory_path() / "remedi_gate_free_joint.xml";
  {
    std::ofstream out(path);
    out << R"(<mujoco><worldbody><geom type="plane" size="1 1 0.1"/>
      <body pos="0 0 1"><freejoint/><geom type="box" size="0.1 0.1 0.1"/></body>
      </worldbody></mujoco>)";
  }
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.string().c_str(), nullptr, error, sizeof error);
  std::filesystem::remove(path);
  REQUIRE(m != nullptr);
  mjData* d = mj_makeData(m);
  sim::ContactGate gate(m);
  CHECK_FALSE(gate.active());
  gate.beforeStep(m, d);
  CHECK((m->opt.disableflags & mjDSBL_CONTACT) == 0);
  mj_deleteData(d);
  mj_deleteModel(m);
}
