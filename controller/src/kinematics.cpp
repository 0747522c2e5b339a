#include "remedi/controller/kinematics.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

#if defined(__SSE2__)
// The same chain on SSE2 registers. Eigen assigns a Matrix3d (or Vector3d) from a 3x3
// product with rows 0 and 1 as one packet, summed in order ((a0 b0 + a1 b1) + a2 b2, pmadd
// being a multiply then an add) and row 2 by coefficient, whose unrolled sum pairs the last
// two (a0 b0 + (a1 b1 + a2 b2)); a sum with a translation is added last. These are those
// operations on the same doubles, so the same results bit for bit (the tests compare with
// the Isometry3d chain), without Eigen's round trips through memory between the products.
struct PoseSse {
  __m128d xy[3];  // rows 0 and 1 of each column of R
  double z[3];    // row 2
  __m128d t_xy;
  double t_z;
};

// A B for B column-major with leading dimension ldb; or A v (+ t).
inline void rotateSse(const PoseSse& a, const double* B, int ldb, PoseSse& out) {
  for (int c = 0; c < 3; ++c) {
    const double b0 = B[ldb * c], b1 = B[ldb * c + 1], b2 = B[ldb * c + 2];
    __m128d xy = _mm_mul_pd(a.xy[0], _mm_set1_pd(b0));
    xy = _mm_add_pd(_mm_mul_pd(a.xy[1], _mm_set1_pd(b1)), xy);
    out.xy[c] = _mm_add_pd(_mm_mul_pd(a.xy[2], _mm_set1_pd(b2)), xy);
    out.z[c] = a.z[0] * b0 + (a.z[1] * b1 + a.z[2] * b2);
  }
}
inline __m128d applyXy(const PoseSse& a, const double* v) {
  const __m128d xy = _mm_mul_pd(a.xy[0], _mm_set1_pd(v[0]));
  return _mm_add_pd(_mm_mul_pd(a.xy[2], _mm_set1_pd(v[2])),
                    _mm_add_pd(_mm_mul_pd(a.xy[1], _mm_set1_pd(v[1])), xy));
}
inline double applyZ(const PoseSse& a, const double* v) {
  return a.z[0] * v[0] + (a.z[1] * v[1] + a.z[2] * v[2]);
}

// a * b for an Isometry3d b (4x4 column-major storage).
inline void timesSse(const PoseSse& a, const Isometry3d& b, PoseSse& out) {
  const double* m = b.matrix().data();
  rotateSse(a, m, 4, out);
  out.t_xy = _mm_add_pd(applyXy(a, m + 12), a.t_xy);
  out.t_z = applyZ(a, m + 12) + a.t_z;
}

// X = a, as setIdentity() then linear() and translation() would leave it.
inline void storeSse(const PoseSse& a, Isometry3d& X) {
  double* m = X.matrix().data();
  for (int c = 0; c < 3; ++c) {
    _mm_storeu_pd(m + 4 * c, a.xy[c]);
    m[4 * c + 2] = a.z[c];
    m[4 * c + 3] = 0.0;
  }
  _mm_storeu_pd(m + 12, a.t_xy);
  m[14] = a.t_z;
  m[15] = 1.0;
}
#endif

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
#if defined(__SSE2__)
  const double zero[3] = {0.0, 0.0, 0.0};  // a joint's rotation has no translation
  PoseSse X_S0_parent;
  X_S0_parent.xy[0] = _mm_set_pd(0.0, 1.0);  // (x, y) = (1, 0)
  X_S0_parent.xy[1] = _mm_set_pd(1.0, 0.0);
  X_S0_parent.xy[2] = _mm_set_pd(0.0, 0.0);
  X_S0_parent.z[0] = X_S0_parent.z[1] = 0.0;
  X_S0_parent.z[2] = 1.0;
  X_S0_parent.t_xy = _mm_set_pd(0.0, 0.0);
  X_S0_parent.t_z = 0.0;
  for (int i = 0; i < kNumJoints; ++i) {
    PoseSse X_S0_joint;
    timesSse(X_S0_parent, model.jointOrigins()[i], X_S0_joint);
    const Vector3d& axis = model.jointAxes()[i];
    _mm_storeu_pd(data.axis_S0[i].data(), applyXy(X_S0_joint, axis.data()));
    data.axis_S0[i][2] = applyZ(X_S0_joint, axis.data());
    _mm_storeu_pd(data.p_S0_J[i].data(), X_S0_joint.t_xy);
    data.p_S0_J[i][2] = X_S0_joint.t_z;
    if (isUnitZ(axis) && std::isfinite(q[i])) {  // jointRotation()'s entries, column-major
      const double s = sc.s[i], c = sc.c[i];
      const double R_joint_L[9] = {c, 0.0 + s, 0.0, 0.0 - s, c, 0.0, 0.0, 0.0, (1.0 - c) + c};
      rotateSse(X_S0_joint, R_joint_L, 3, X_S0_parent);
    } else {
      const Eigen::Matrix3d R_joint_L = jointRotation(q[i], axis, false, 0.0, 0.0);
      rotateSse(X_S0_joint, R_joint_L.data(), 3, X_S0_parent);
    }
    X_S0_parent.t_xy = _mm_add_pd(applyXy(X_S0_joint, zero), X_S0_joint.t_xy);
    X_S0_parent.t_z = applyZ(X_S0_joint, zero) + X_S0_joint.t_z;
    storeSse(X_S0_parent, data.X_S0_L[i]);
  }
  PoseSse X;
  timesSse(X_S0_parent, model.X_L7_flange(), X);
  storeSse(X, data.X_S0_flange);
  timesSse(X_S0_parent, model.X_L7_ft(), X);
  storeSse(X, data.X_S0_ft);
  timesSse(X_S0_parent, model.X_L7_tip(), X);
  storeSse(X, data.X_S0_P);
#else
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
#endif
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

void forwardKinematicsUnkept(const RobotModel& model, const Vector7d& q, KinematicsData& data) {
  KinematicsMemo& memo = t_memo;
  const std::uint64_t id = model.instance();
  for (const KeptKinematics& k : memo.kept) {
    if (k.model == id && sameBits(k.q, q)) {
      if (&data != &k.data) data = k.data;
      return;
    }
  }
  JointSines sc;
  for (int i = 0; i < kNumJoints; ++i) {
    if (!std::isfinite(q[i])) {  // jointRotation() does not read them
      sc.s[i] = sc.c[i] = std::numeric_limits<double>::quiet_NaN();
    } else {
      sc.s[i] = std::sin(q[i]);
      sc.c[i] = std::cos(q[i]);
    }
  }
  computeForwardKinematics(model, q, sc, data);
}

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
