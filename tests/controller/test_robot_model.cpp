#include <catch2/catch.hpp>

#include <string>

#include "remedi/controller/robot_model.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;
using Catch::Matchers::Contains;

namespace {

// A minimal URDF with `n` revolute joints (and an optional joint of another type) plus the
// fixed frames the loader requires.
std::string chainUrdf(int n, const std::string& extra_joint_type = "") {
  std::string xml = "<robot name='t'><link name='base_link'/>";
  std::string parent = "base_link";
  for (int i = 1; i <= n; ++i) {
    const std::string link = "l" + std::to_string(i);
    xml += "<joint name='j" + std::to_string(i) + "' type='revolute'><parent link='" + parent +
           "'/><child link='" + link +
           "'/><origin xyz='0 0 0.1'/><axis xyz='0 0 1'/>"
           "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint>"
           "<link name='" + link + "'><inertial><mass value='1'/>"
           "<inertia ixx='0.1' ixy='0' ixz='0' iyy='0.1' iyz='0' izz='0.1'/></inertial></link>";
    parent = link;
  }
  if (!extra_joint_type.empty()) {
    xml += "<joint name='jx' type='" + extra_joint_type + "'><parent link='" + parent +
           "'/><child link='lx'/><axis xyz='1 0 0'/>"
           "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint><link name='lx'/>";
    parent = "lx";
  }
  for (const char* frame : {"flange", "ft_frame", "tip"}) {
    xml += std::string("<joint name='") + frame + "_j' type='fixed'><parent link='" + parent +
           "'/><child link='" + frame + "'/></joint><link name='" + frame + "'/>";
    parent = frame;
  }
  return xml + "</robot>";
}

}  // namespace

TEST_CASE("The project URDF loads as 7 revolute joints with limits and masses") {
  const RobotModel model = RobotModel::fromUrdfFile(test::projectPath("models/remedi_arm.urdf"));
  for (int i = 0; i < kNumJoints; ++i) {
    CHECK(model.jointNames()[i] == "joint" + std::to_string(i + 1));
    CHECK(model.limits()[i].lower < model.limits()[i].upper);
    CHECK(model.limits()[i].velocity > 0.0);
    CHECK(model.limits()[i].effort > 0.0);
    CHECK(model.links()[i].mass > 0.0);
  }
  // Sum of the URDF's <mass> values: 7 links + F/T sensor + probe.
  CHECK(model.totalMass() == Approx(4.0 + 3.0 + 3.5 + 1.5 + 2.5 + 1.2 + 0.4 + 0.25 + 0.35));
  CHECK(model.toolBelowFt().mass == Approx(0.35));
}

TEST_CASE("A minimal 7-joint URDF loads") {
  const RobotModel model = RobotModel::fromUrdfString(chainUrdf(7), "inline");
  CHECK(model.jointNames()[6] == "j7");
  CHECK(model.jointOrigins()[3].translation().z() == Approx(0.1));
}

TEST_CASE("URDF errors name the source and what was wrong") {
  SECTION("missing file") {
    CHECK_THROWS_WITH(RobotModel::fromUrdfFile("/nonexistent/arm.urdf"),
                      Contains("/nonexistent/arm.urdf") && Contains("no such file"));
  }
  SECTION("malformed XML") {
    CHECK_THROWS_WITH(RobotModel::fromUrdfString("<robot name='x'><link", "bad.urdf"),
                      Contains("bad.urdf") && Contains("malformed URDF"));
  }
  SECTION("too few joints") {
    CHECK_THROWS_WITH(RobotModel::fromUrdfString(chainUrdf(6), "six.urdf"),
                      Contains("six.urdf") && Contains("expected 7 revolute joints") &&
                          Contains("got 6"));
  }
  SECTION("too many joints") {
    CHECK_THROWS_WITH(RobotModel::fromUrdfString(chainUrdf(8), "eight.urdf"),
                      Contains("got more"));
  }
  SECTION("a prismatic joint on the chain") {
    CHECK_THROWS_WITH(RobotModel::fromUrdfString(chainUrdf(6, "prismatic"), "p.urdf"),
                      Contains("joint 'jx'") && Contains("expected revolute or fixed"));
  }
  SECTION("missing tip frame") {
    CHECK_THROWS_WITH(RobotModel::fromUrdfString(chainUrdf(7), "t.urdf", "base_link", "probe_tip"),
                      Contains("link 'probe_tip'"));
  }
}

TEST_CASE("combine() follows the parallel-axis theorem") {
  // Two 1 kg point masses at x = +-1: com at 0, I = diag(0, 2, 2).
  BodyInertia a, b;
  a.mass = b.mass = 1.0;
  a.com = Vector3d(1, 0, 0);
  b.com = Vector3d(-1, 0, 0);
  const BodyInertia c = combine(a, b);
  CHECK(c.mass == Approx(2.0));
  CHECK(c.com.norm() == Approx(0.0).margin(1e-15));
  CHECK(c.inertia_com(0, 0) == Approx(0.0).margin(1e-15));
  CHECK(c.inertia_com(1, 1) == Approx(2.0));
  CHECK(c.inertia_com(2, 2) == Approx(2.0));
}
