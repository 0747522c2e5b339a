#include "remedi/controller/kinematics.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace remedi {

namespace {

// One pose as a rotation and a translation, for the chain's products: the same Eigen
// expressions as Isometry3d's product (linear = A.linear() B.linear(), translation =
// A.linear() b + a), so the same sums in the same order and bit for bit its results, but
// inline and on 3x3 storage instead of a call per product on 4x4.
struct Pose {
  Eigen::Matrix3d R;
  Vector3d t;
};

inline Pose operator*(const Pose& a, const Isometry3d& b) {
  const Eigen::Matrix3d R_b = b.linear();
  const Vector3d t_b = b.translation();
  return {a.R * R_b, a.R * t_b + a.t};
}

inline void store(const Pose& a, Isometry3d& X) {
  X.matrix().setIdentity();
  X.linear() = a.R;
  X.translation() = a.t;
}

bool isUnitZ(const Vector3d& axis) {  // bit for bit (0, 0, 1): a -0 would sign the zeros
  const Vector3d z = Vector3d::UnitZ();
  return std::memcmp(axis.data(), z.data(), sizeof(double) * 3) == 0;
}

// Eigen::AngleAxisd(q, axis).toRotationMatrix(), bit for bit. About z (every joint of the
// arm) its expressions reduce to these with the same roundings: sin_axis = (s 0, s 0, s),
// cos1_axis = ((1 - c) 0, (1 - c) 0, 1 - c) = (+0, +0, 1 - c) as 1 - c >= 0, so the
// off-diagonal terms are +0 - s, +0 + s, and +0 +- (+-0) = +0 elsewhere; the diagonal is
// +0 + c = c (a double's cosine is never 0) and (1 - c) + c. Not for a non-finite q, whose
// NaNs Eigen's products spread to the zeros too.
// s, c: std::sin(q), std::cos(q) (only read about z, for a finite q).
Eigen::Matrix3d jointRotation(double q, const Vector3d& axis, bool about_z, double s, double c) {
  if (!about_z || !std::isfinite(q)) return Eigen::AngleAxisd(q, axis).toRotationMatrix();
  Eigen::Matrix3d R;
  R << c, 0.0 - s, 0.0,  //
      0.0 + s, c, 0.0,   //
      0.0, 0.0, (1.0 - c) + c;
  return R;
}

// The sines and cosines of one configuration's angles.
struct JointSines {
  std::array<double, kNumJoints> s{}, c{};
};

// The chain itself, with sc holding std::sin and std::cos of each q[i].
void computeForwardKinematics(const RobotModel& model, const Vector7d& q, const JointSines& sc,
                              KinematicsData& data) {
  const Vector3d zero(0.0, 0.0, 0.0);  // a joint's rotation has no translation
  Pose X_S0_parent{Eigen::Matrix3d::Identity(), zero};
  for (int i = 0; i < kNumJoints; ++i) {
    const Pose X_S0_joint = X_S0_parent * model.jointOrigins()[i];
    const Vector3d& axis = model.jointAxes()[i];
    data.axis_S0[i] = X_S0_joint.R * axis;
    data.p_S0_J[i] = X_S0_joint.t;
    const Eigen::Matrix3d R_joint_L = jointRotation(q[i], axis, isUnitZ(axis), sc.s[i], sc.c[i]);
    X_S0_parent = Pose{X_S0_joint.R * R_joint_L, X_S0_joint.R * zero + X_S0_joint.t};
    store(X_S0_parent, data.X_S0_L[i]);
  }
  const Pose& X_S0_L7 = X_S0_parent;
  store(X_S0_L7 * model.X_L7_flange(), data.X_S0_flange);
  store(X_S0_L7 * model.X_L7_ft(), data.X_S0_ft);
  store(X_S0_L7 * model.X_L7_tip(), data.X_S0_P);
}

// The last two results of this thread, by model and angles. A tick asks for the same FK more
// than once: the controller at the measured angles, the IK at its command, then the board's
// gravity compensation at the measured angles again. FK is a function of the model and the
// bits of q alone, so a kept result is the one the chain would give, bit for bit. A miss
// still reuses the sine and cosine of every angle that has the bits of the same joint's
// angle in a kept result (an encoder that did not move since the last tick): std::sin and
// std::cos are functions of those bits alone.
struct KeptKinematics {
  std::uint64_t model = 0;  // RobotModel::instance(); 0: empty
  Vector7d q = Vector7d::Zero();
  JointSines sc;
  KinematicsData data;
  std::uint64_t used = 0;
};
struct KinematicsMemo {
  std::array<KeptKinematics, 2> kept;
  std::uint64_t clock = 0;
};
thread_local KinematicsMemo t_memo;

bool sameBits(const Vector7d& a, const Vector7d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * kNumJoints) == 0;
}

}  // namespace

void forwardKinematics(const RobotModel& model, const Vector7d& q, KinematicsData& data) {
  KinematicsMemo& memo = t_memo;
  const std::uint64_t id = model.instance();
  ++memo.clock;
  for (KeptKinematics& k : memo.kept) {
    if (k.model == id && sameBits(k.q, q)) {
      if (&data != &k.data) data = k.data;
      k.used = memo.clock;
      return;
    }
  }
  JointSines sc;
  for (int i = 0; i < kNumJoints; ++i) {
    const KeptKinematics* same = nullptr;
    for (const KeptKinematics& k : memo.kept) {
      if (k.model != 0 && std::memcmp(&k.q[i], &q[i], sizeof(double)) == 0) same = &k;
    }
    if (!std::isfinite(q[i])) {  // jointRotation() does not read them
      sc.s[i] = sc.c[i] = std::numeric_limits<double>::quiet_NaN();
    } else if (same != nullptr) {
      sc.s[i] = same->sc.s[i];
      sc.c[i] = same->sc.c[i];
    } else {
      sc.s[i] = std::sin(q[i]);
      sc.c[i] = std::cos(q[i]);
    }
  }
  computeForwardKinematics(model, q, sc, data);
  KeptKinematics& oldest = memo.kept[0].used <= memo.kept[1].used ? memo.kept[0] : memo.kept[1];
  oldest.model = id;
  oldest.q = q;
  oldest.sc = sc;
  oldest.data = data;
  oldest.used = memo.clock;
}

Matrix67d pointJacobian(const KinematicsData& data, const Vector3d& p_S0) {
  Matrix67d J;
  for (int i = 0; i < kNumJoints; ++i) {
    const Vector3d& a = data.axis_S0[i];
    J.block<3, 1>(0, i) = a.cross(p_S0 - data.p_S0_J[i]);
    J.block<3, 1>(3, i) = a;
  }
  return J;
}

Vector7d gravityTorque(const RobotModel& model, const KinematicsData& data) {
  // Generalised gravity force on joint j: sum over links i >= j of
  // (a_j x (c_i - p_j)) . m_i g. Accumulating mass and first moment from the tip makes
  // it O(n). The holding torque is its negative.
  const Vector3d& g = model.gravity_S0();
  double mass_below = 0.0;
  Vector3d moment_below = Vector3d::Zero();  // sum of m_i c_i [kg m]
  Vector7d tau;
  for (int j = kNumJoints - 1; j >= 0; --j) {
    const BodyInertia& link = model.links()[j];
    mass_below += link.mass;
    moment_below += link.mass * (data.X_S0_L[j] * link.com);
    const Vector3d lever = moment_below - mass_below * data.p_S0_J[j];
    tau[j] = -data.axis_S0[j].cross(lever).dot(g);
  }
  return tau;
}

}  // namespace remedi
