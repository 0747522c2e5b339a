// Skips MuJoCo's collision stage on steps where a conservative bound proves that no geom pair
// can touch: then mj_collision would find no contact, and a step with contacts disabled is the
// same step, bit for bit (no contact, no contact constraint either way). On the other steps the
// collision stage runs as usual, so the physics is exactly MuJoCo's.
//
// The bound. Every pair MuJoCo could test (contype/conaffinity compatible, not in the same
// welded body; the parent filter is not used, so the set is a superset) has one member that
// moves with the arm. At a reference configuration q_ref (its kinematics computed by
// mj_kinematics) the gate takes the moving member's bounding sphere (geom_xpos, geom_rbound)
// and a lower bound of its distance to the other member (the exact shape for a static plane,
// box, sphere, capsule, cylinder or ellipsoid; the bounding sphere otherwise), less the pair's
// margin and a 0.1 mm cushion: the pair's clearance C. Moving from q_ref to q, hinge joint j
// turning by dq_j carries the sphere's centre at most |dq_j| r_j, r_j its distance from the
// joint's axis at q_ref (turning the joints from the base outwards, each turn moves the
// joint's subtree rigidly, so r_j stays what it was at q_ref). So while
//     sum_j |q_j - q_ref,j| max_pairs(r_pair,j / C_pair) + G / min_pairs(C_pair) < 1,
// no pair is closer than its margin, G being how much any static geom has grown since q_ref
// (the breathing skin: a shape whose sizes grow by at most G stays within G of the old one).
// The reference is renewed when half of that budget is used; renewing costs one
// mj_kinematics, which mj_step then repeats from the same qpos with the same result.
//
// Models the gate cannot bound (a joint other than a hinge, mocap bodies, explicit <pair>s, a
// contact filter callback, contacts already disabled) are stepped as they are. It owns the
// mjDSBL_CONTACT bit of the model it is given.
#pragma once

#include <cstdint>
#include <vector>

#include <mujoco/mujoco.h>

namespace remedi::sim {

class ContactGate {
 public:
  explicit ContactGate(const mjModel* m);

  /// Before mj_step (or mj_step1) from the state in `d`: sets or clears mjDSBL_CONTACT in
  /// m->opt.disableflags for this step. May run mj_kinematics on `d` (same qpos, same result).
  /// Allocation-free.
  void beforeStep(mjModel* m, mjData* d);

  /// After the step: clears the bit again, so that whoever else runs the model (mj_forward on
  /// this or another mjData) gets its collisions.
  void afterStep(mjModel* m) const {
    if (active_) m->opt.disableflags &= ~mjDSBL_CONTACT;
  }

  /// False when the model is one the gate leaves alone (see above).
  bool active() const { return active_; }
  /// Steps seen, and those whose collision stage was skipped.
  std::int64_t steps() const { return steps_; }
  std::int64_t skipped() const { return skipped_; }
  /// Times the reference was renewed.
  std::int64_t renewals() const { return renewals_; }
  /// Geom pairs the gate bounds.
  int pairCount() const { return static_cast<int>(pairs_.size()); }

 private:
  struct Moving {
    int geom;
    std::vector<int> joints;  // hinge joints between the world and the geom's body
  };
  struct StaticGeom {
    int geom;
    int body;
    double size[3], rbound;  // at the reference
  };
  struct Span {  // ids [begin, end) of static geoms, or of their bodies
    int begin, end;
  };
  struct Pair {
    int a;  // index into moving_
    int b;  // index into moving_ (b_moving) or statics_
    bool b_moving;
  };

  bool renew(const mjModel* m, mjData* d);  // false: some pair may touch
  double budgetUsed(const mjModel* m, const mjData* d) const;
  bool staticsUnchanged(const mjModel* m) const;
  double growth(const mjModel* m) const;

  bool active_ = false;
  bool contact_disabled_by_model_ = false;
  std::vector<Moving> moving_;
  std::vector<StaticGeom> statics_;
  std::vector<Pair> pairs_;
  std::vector<int> qpos_adr_;  // per joint (njnt)
  std::vector<int> contype_, conaffinity_;
  // mjModel's numbers of the static geoms and their bodies at the reference, which must not
  // change (whole arrays as mjModel holds them; only the spans' entries are used).
  std::vector<Span> geom_spans_, body_spans_;
  std::vector<double> geom_pos_, geom_quat_, geom_margin_, body_pos_, body_quat_;
  int enableflags_ = 0;
  double o_margin_ = 0.0;

  // The reference.
  bool have_reference_ = false;
  std::vector<double> q_ref_;   // per joint
  std::vector<double> weight_;  // per joint: max over pairs of r_j / C
  std::vector<double> lever_;   // [moving][joint]: r_j of the moving geoms at the reference
  double inv_min_clearance_ = 0.0;
  int backoff_ = 0;  // steps to run plainly before trying to renew again

  std::int64_t steps_ = 0, skipped_ = 0, renewals_ = 0;
};

}  // namespace remedi::sim
