// Seeded random joint configurations for property tests.
#pragma once

#include <random>

#include "remedi/controller/robot_model.hpp"

namespace remedi::test {

/// Uniform inside the joint limits of `model`, from a fixed seed.
class RandomConfigurations {
 public:
  explicit RandomConfigurations(const RobotModel& model, unsigned seed = 12345)
      : model_(model), rng_(seed) {}
  Vector7d withinLimits() {
    Vector7d q;
    for (int i = 0; i < kNumJoints; ++i) {
      std::uniform_real_distribution<double> u(model_.limits()[i].lower, model_.limits()[i].upper);
      q[i] = u(rng_);
    }
    return q;
  }
  /// Any angle in [-2 pi, 2 pi], limits ignored.
  Vector7d anyAngles() {
    std::uniform_real_distribution<double> u(-6.283185307179586, 6.283185307179586);
    Vector7d q;
    for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng_);
    return q;
  }

 private:
  const RobotModel& model_;
  std::mt19937 rng_;
};

}  // namespace remedi::test
