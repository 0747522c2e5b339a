// The firmware twin's static-friction compensation (controller/joint_firmware.cpp): a
// feed-forward of the identified friction along the PC's planned velocity, checked against
// its closed form. A compensation switched by the position loop's demand (kp e + dq_ff)
// limit-cycled the joints around a slowly moving reference (docs/model-parameters.md).
#include <catch2/catch.hpp>

#include <string>

#include "remedi/controller/joint_firmware.hpp"
#include "remedi/controller/robot_model.hpp"

using namespace remedi;

namespace {

struct Board {
  RobotModel model =
      RobotModel::fromUrdfFile(std::string(REMEDI_TEST_ROOT) + "/models/remedi_arm.urdf");
  FirmwareParams params = [] {
    FirmwareParams p;
    for (auto& j : p.joints) {
      j.kp_position = 40.0;
      j.static_friction = 2.0;
      j.friction_threshold = 0.01;
      j.counts_per_rad = 1.0e6;
    }
    return p;
  }();
  JointFirmware firmware{model, params};
  FirmwareSample sample;  // every joint at count 0: q_s = 0, at rest
  FirmwareOutput out;

  Board() { firmware.setHomed(sample, Vector7d::Zero()); }
  // One period with the arm still at q = 0: the compensation part of the torque demand.
  Vector7d tauF(const Vector7d& q_sd, const Vector7d& dq_ff,
                std::uint8_t features = features::kFrictionCompensation,
                JointSpaceCommand mode = JointSpaceCommand::kTrack) {
    FirmwareCommand c;
    c.c_js = mode;
    c.q_sd = q_sd;
    c.dq_ff = dq_ff;
    c.features = features;
    firmware.step(sample, c, out);
    return out.tau_f;
  }
};

}  // namespace

TEST_CASE("Friction compensation does not switch on the position error") {
  Board b;
  // A position error of +-1 mrad makes the position loop demand kp e = +-40 mrad/s, four
  // times the threshold; with the reference standing still (no planned velocity) there is
  // no motion to compensate, whatever the sign of the error.
  for (double e : {1e-3, -1e-3, 0.3e-3, -0.3e-3, 1e-3}) {
    const Vector7d tau_f = b.tauF(Vector7d::Constant(e), Vector7d::Zero());
    INFO("position error " << e * 1e3 << " mrad");
    CHECK(tau_f.cwiseAbs().maxCoeff() == 0.0);
  }
}

TEST_CASE("Friction compensation is static_friction x clamp(dq_ff / threshold, -1, 1)") {
  Board b;
  const Vector7d q_sd = Vector7d::Zero();
  // (planned velocity [rad/s], expected fraction of static_friction)
  const std::pair<double, double> cases[] = {{0.005, 0.5}, {0.02, 1.0},    {-0.0025, -0.25},
                                             {-0.5, -1.0}, {0.01, 1.0},    {0.0, 0.0},
                                             {0.001, 0.1}, {-0.009, -0.9}, {0.005, 0.5}};
  for (const auto& [ff, fraction] : cases) {
    const Vector7d tau_f = b.tauF(q_sd, Vector7d::Constant(ff));
    INFO("dq_ff " << ff << " rad/s");
    for (int i = 0; i < kNumJoints; ++i) CHECK(tau_f[i] == Approx(2.0 * fraction).margin(1e-12));
  }
  // It is part of the torque demand: the same command without the feature differs by it.
  Board on, off;
  on.tauF(q_sd, Vector7d::Constant(0.005));
  off.tauF(q_sd, Vector7d::Constant(0.005), 0);
  CHECK(off.out.tau_f.isZero());
  for (int i = 0; i < kNumJoints; ++i) {
    CHECK(on.out.tau_d[i] - off.out.tau_d[i] == Approx(1.0).margin(1e-9));
  }
  // Off with the feature off, and in Hold (the board holds still: no planned motion).
  CHECK(b.tauF(q_sd, Vector7d::Constant(0.02), 0).isZero());
  CHECK(b.tauF(q_sd, Vector7d::Constant(0.02), features::kFrictionCompensation,
               JointSpaceCommand::kHold)
            .isZero());
}
