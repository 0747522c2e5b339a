#include <benchmark/benchmark.h>

#include "exam_window.hpp"

#include "remedi/controller/kinematics.hpp"

using namespace remedi;

namespace {
const RobotModel& model() {
  static const RobotModel m =
      RobotModel::fromUrdfFile(bench::projectRoot() + "/models/remedi_arm.urdf");
  return m;
}
}  // namespace

static void BM_ForwardKinematics(benchmark::State& state) {
  KinematicsData data;
  Vector7d q = Vector7d::Constant(0.3);
  for (auto _ : state) {
    q[0] += 1e-9;
    forwardKinematics(model(), q, data);
    benchmark::DoNotOptimize(data.X_S0_P);
  }
}
BENCHMARK(BM_ForwardKinematics);

static void BM_FkJacobianGravity(benchmark::State& state) {
  KinematicsData data;
  Vector7d q = Vector7d::Constant(0.3);
  for (auto _ : state) {
    q[0] += 1e-9;
    forwardKinematics(model(), q, data);
    Matrix67d J = tipJacobian(data);
    Vector7d tau = gravityTorque(model(), data);
    benchmark::DoNotOptimize(J);
    benchmark::DoNotOptimize(tau);
  }
}
BENCHMARK(BM_FkJacobianGravity);
