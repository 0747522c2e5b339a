// sim::Plant::step calls MuJoCo's stage functions itself (mj_step1 and mj_step2 without
// mj_camlight, which the renderer calls before it draws; mj_kinematics without placing again
// what is welded to the world; mj_sensorAcc's F/T sensor without every other body's
// mj_rnePostConstraint). The oracle is MuJoCo's own mj_step1, the same forces, mj_step2 on the
// same scene file loaded again: after every step the whole mjData (its info header and its
// whole buffer: state, kinematics, inertia, contacts, constraints, solver, sensors, the cameras'
// and lights' poses once mj_camlight has run) must be equal bit for bit, but for the
// accelerations and forces of mj_rnePostConstraint (cacc, cfrc_int, cfrc_ext), which only the
// acceleration-stage sensors read, equal for the F/T sensor's body only. With the probe
// pressing on the abdomen (the tissue's forces, the F/T sensor loaded) and with the arm or the
// probe falling onto the bed (rigid contacts), the bed moving.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include <mujoco/mjxmacro.h>

#include "remedi/sim/plant.hpp"
#include "support/ik_solve.hpp"
#include "support/mujoco_fixture.hpp"
#include "support/sim_board.hpp"

using namespace remedi;

namespace {

const std::string kScene = test::projectPath("models/remedi_scene.xml");

struct Oracle {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  // The scene loaded again, with the history of sim::Plant(path) then reset(q): a forward pass,
  // then a reset to q and another one (mjData's buffer holds what earlier steps left beyond
  // its counts, so that the two must have done the same).
  // `pm`: the plant's model at its reset, whose joint numbers (brakes engaged at power-up:
  // friction and its constraint) the reset's forward pass saw; nullptr: the MJCF's.
  explicit Oracle(const Vector7d& q, const mjModel* pm = nullptr) {
    char error[1000] = "";
    m = mj_loadXML(kScene.c_str(), nullptr, error, sizeof error);
    REQUIRE(m != nullptr);
    d = mj_makeData(m);
    mj_forward(m, d);
    mj_resetData(m, d);
    if (pm != nullptr) copyJoints(pm);
    for (int i = 0; i < 7; ++i) d->qpos[m->jnt_qposadr[i]] = q[i];
    mj_forward(m, d);
  }
  ~Oracle() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  // MuJoCo's step of what the plant's step just did: the model's numbers the board and the
  // world's events set before it (brakes, friction, an obstacle moved) and its controls, then
  // mj_step1, then the forces and skin sizes that the plant's hook set between its two halves,
  // then mj_step2.
  void stepAs(const mjModel* pm, const mjData* pd) {
    copyJoints(pm);
    copy(pm->geom_pos, m->geom_pos, 3 * m->ngeom);
    copy(pd->ctrl, d->ctrl, m->nu);
    mj_step1(m, d);
    copy(pd->xfrc_applied, d->xfrc_applied, 6 * m->nbody);
    copy(pm->geom_size, m->geom_size, 3 * m->ngeom);
    copy(pm->geom_rbound, m->geom_rbound, m->ngeom);
    mj_step2(m, d);
  }
  // What the board sets on the joints: friction, damping, a gripping brake's constraint.
  void copyJoints(const mjModel* pm) {
    copy(pm->dof_frictionloss, m->dof_frictionloss, m->nv);
    copy(pm->dof_damping, m->dof_damping, m->nv);
    copy(pm->dof_solref, m->dof_solref, mjNREF * m->nv);
    copy(pm->dof_solimp, m->dof_solimp, mjNIMP * m->nv);
  }
  static void copy(const mjtNum* from, mjtNum* to, int n) {
    std::memcpy(to, from, sizeof(mjtNum) * static_cast<std::size_t>(n));
  }
};

// The mjData array that holds byte `offset` of the buffer.
std::string fieldAt(const mjData* d, std::size_t offset) {
  std::string name = "?";
  std::size_t best = 0;
  const auto* base = static_cast<const char*>(d->buffer);
#define X(type, field, nr, nc)                                                                \
  {                                                                                           \
    const auto at = static_cast<std::size_t>(reinterpret_cast<const char*>(d->field) - base); \
    if (at <= offset && at >= best) {                                                         \
      best = at;                                                                              \
      name = #field;                                                                          \
    }                                                                                         \
  }
  MJDATA_POINTERS
#undef X
  return name + " +" + std::to_string(offset - best) + " bytes";
}

// The info header field by field (no padding; the solver's statistics of the iterations it
// made), then the whole buffer.
std::string firstDifference(const mjModel* m, const mjData* a, const mjData* b) {
  if (a->nbuffer != b->nbuffer) return "nbuffer";
  if (a->pstack != b->pstack) return "pstack";
  if (a->maxuse_con != b->maxuse_con) return "maxuse_con";
  if (a->maxuse_efc != b->maxuse_efc) return "maxuse_efc";
  for (int i = 0; i < mjNWARNING; ++i) {
    if (a->warning[i].number != b->warning[i].number ||
        a->warning[i].lastinfo != b->warning[i].lastinfo) {
      return "warning " + std::to_string(i);
    }
  }
  for (int i = 0; i < mjNTIMER; ++i) {
    if (a->timer[i].number != b->timer[i].number ||
        std::memcmp(&a->timer[i].duration, &b->timer[i].duration, sizeof(mjtNum)) != 0) {
      return "timer " + std::to_string(i);
    }
  }
  if (a->solver_iter != b->solver_iter || a->solver_nnz != b->solver_nnz) return "solver_iter";
  const int iterations = std::min(a->solver_iter, mjNSOLVER);
  if (std::memcmp(a->solver, b->solver,
                  sizeof(mjSolverStat) * static_cast<std::size_t>(iterations)) != 0) {
    return "solver";
  }
  if (std::memcmp(a->solver_fwdinv, b->solver_fwdinv, sizeof a->solver_fwdinv) != 0) {
    return "solver_fwdinv";
  }
  if (a->ne != b->ne || a->nf != b->nf || a->nefc != b->nefc || a->ncon != b->ncon) {
    return "ne/nf/nefc/ncon";
  }
  if (std::memcmp(&a->time, &b->time, sizeof(mjtNum)) != 0) return "time";
  if (std::memcmp(a->energy, b->energy, sizeof a->energy) != 0) return "energy";
  // The contacts found, without each mjContact's trailing padding (what a struct copy leaves
  // there is not state); the rest of the buffer byte for byte (the contact array left out).
  constexpr std::size_t kContactBytes = offsetof(mjContact, efc_address) + sizeof(int);
  for (int c = 0; c < a->ncon; ++c) {
    if (std::memcmp(a->contact + c, b->contact + c, kContactBytes) != 0) {
      return "contact " + std::to_string(c);
    }
  }
  // mj_rnePostConstraint's accelerations and forces, which only the acceleration-stage
  // sensors read: of the F/T sensor's body (the plant computes no other body's).
  const int ft_body = m->site_bodyid[m->sensor_objid[0]];
  const struct {
    const char* name;
    const mjtNum *a, *b;
  } rne[] = {{"cacc", a->cacc, b->cacc},
             {"cfrc_int", a->cfrc_int, b->cfrc_int},
             {"cfrc_ext", a->cfrc_ext, b->cfrc_ext}};
  for (const auto& r : rne) {
    if (std::memcmp(r.a + 6 * ft_body, r.b + 6 * ft_body, 6 * sizeof(mjtNum)) != 0) {
      return std::string(r.name) + " of the F/T body";
    }
  }
  // The rest of the buffer byte for byte: all but the contact array and those three.
  const auto* pa = static_cast<const unsigned char*>(a->buffer);
  const auto* pb = static_cast<const unsigned char*>(b->buffer);
  auto at = [pa](const void* p) {
    return static_cast<std::size_t>(static_cast<const unsigned char*>(p) - pa);
  };
  const std::size_t body6 = 6 * sizeof(mjtNum) * static_cast<std::size_t>(m->nbody);
  std::vector<std::pair<std::size_t, std::size_t>> skip = {
      {at(a->contact), at(a->contact) + sizeof(mjContact) * static_cast<std::size_t>(m->nconmax)},
      {at(a->cacc), at(a->cacc) + body6},
      {at(a->cfrc_int), at(a->cfrc_int) + body6},
      {at(a->cfrc_ext), at(a->cfrc_ext) + body6}};
  std::sort(skip.begin(), skip.end());
  std::size_t from = 0;
  skip.push_back({static_cast<std::size_t>(a->nbuffer), static_cast<std::size_t>(a->nbuffer)});
  for (const auto& [begin, end] : skip) {
    if (begin > from && std::memcmp(pa + from, pb + from, begin - from) != 0) {
      std::size_t i = from;
      while (pa[i] == pb[i]) ++i;
      return "buffer: " + fieldAt(a, i);
    }
    from = std::max(from, end);
  }
  return "";
}

}  // namespace

TEST_CASE_METHOD(test::MujocoTest,
                 "A plant step equals MuJoCo's mj_step1 and mj_step2: the whole mjData, the probe "
                 "pressing on the abdomen") {
  test::SimBoard rig(7);
  REQUIRE(rig.board.configure() == hal::HalStatus::kOk);
  REQUIRE(rig.board.activate() == hal::HalStatus::kOk);
  // Top of the abdomen at rest (the MJCF's patient and abdomen), the probe 5 mm above it,
  // then driven 15 mm into the skin in 0.5 s and held there (breathing: models/patient.yaml).
  const Vector3d top(0.62, 0.2, 0.03);
  bool ok = false;
  const Vector7d q_above = test::solveTipPose(rig.model, rig.q_init, top + Vector3d(0, 0, 0.005),
                                              test::probeDown(), &ok);
  REQUIRE(ok);
  const Vector7d q_in =
      test::solveTipPose(rig.model, q_above, top - Vector3d(0, 0, 0.015), test::probeDown(), &ok);
  REQUIRE(ok);
  rig.board.reset(q_above, true);
  sim::Plant& plant = rig.plant;
  Oracle oracle(q_above, plant.model());

  hal::JointsCommand cmd;
  cmd.c_js = JointSpaceCommand::kTrack;
  cmd.features = features::kGravityCompensation;
  int in_contact = 0, max_ncon_efc = 0;
  double max_fz = 0.0;
  for (int k = 0; k < 800; ++k) {
    const double s = std::min(1.0, k / 500.0);
    cmd.sequence = static_cast<std::uint32_t>(k + 1);
    cmd.q_sd = q_above + s * (q_in - q_above);
    REQUIRE(rig.board.write(cmd) == hal::HalStatus::kOk);
    oracle.stepAs(plant.model(), plant.data());
    // What the renderer does before it draws: then the cameras and lights are placed too.
    mj_camlight(plant.model(), plant.data());
    INFO("step " << k);
    REQUIRE(firstDifference(plant.model(), plant.data(), oracle.d) == "");
    if (rig.tissue.truth().in_contact) ++in_contact;
    max_ncon_efc = std::max(max_ncon_efc, plant.data()->nefc);
    max_fz = std::max(max_fz, std::abs(plant.ftSample().force_ft.norm()));
  }
  // The probe was on the skin for most of it, the F/T sensor loaded, constraints active.
  CHECK(in_contact > 400);
  CHECK(max_fz > 5.0);
  CHECK(max_ncon_efc > 0);
  requireNoWarnings(plant);
}

TEST_CASE_METHOD(test::MujocoTest,
                 "A plant step equals MuJoCo's mj_step1 and mj_step2: the whole mjData, an arm "
                 "falling onto the mattress, which moves") {
  // Link 6 lands on it; turned the other way at joint 6, the probe does (its contacts load the
  // F/T sensor's body).
  Vector7d q = (Vector7d() << 0.5, 0.3316, 0.192, -0.9076, 0.0698, -0.9948, -1.710).finished();
  const bool probe = GENERATE(false, true);
  if (probe) q[5] = 0.0;
  INFO((probe ? "the probe" : "link 6") << " onto the mattress");
  sim::Plant plant(kScene);
  plant.reset(q);
  Oracle oracle(q);
  const int mattress = plant.id(mjOBJ_GEOM, "mattress");
  const int ft_body = plant.model()->site_bodyid[plant.id(mjOBJ_SITE, "ft")];
  const Vector3d p_mattress = Eigen::Map<const Vector3d>(plant.model()->geom_pos + 3 * mattress);
  int contact_steps = 0, probe_contact_steps = 0;
  for (int k = 0; k < 600; ++k) {
    // The mattress rises by 2 cm while the arm falls: its geom must be placed again.
    if (k == 250) plant.placeWorldGeom(mattress, p_mattress + Vector3d(0, 0, 0.02));
    plant.setJointTorque(Vector7d::Zero());
    plant.step();
    oracle.stepAs(plant.model(), plant.data());
    mj_camlight(plant.model(), plant.data());
    INFO("step " << k);
    REQUIRE(firstDifference(plant.model(), plant.data(), oracle.d) == "");
    const mjData* d = plant.data();
    if (d->ncon > 0) ++contact_steps;
    for (int c = 0; c < d->ncon; ++c) {
      const int b1 = plant.model()->geom_bodyid[d->contact[c].geom1];
      const int b2 = plant.model()->geom_bodyid[d->contact[c].geom2];
      if (b1 == ft_body || b2 == ft_body) {
        ++probe_contact_steps;
        break;
      }
    }
  }
  CHECK(contact_steps > 20);  // it lands at about 0.3 s
  if (probe) CHECK(probe_contact_steps > 20);
  requireNoWarnings(plant);
}
