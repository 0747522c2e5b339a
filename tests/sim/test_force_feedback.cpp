#include <catch2/catch.hpp>

#include <cmath>

#include "remedi/sim/force_feedback.hpp"
#include "support/alloc_counter.hpp"

using namespace remedi;
using namespace remedi::sim;
using Catch::Matchers::Contains;

TEST_CASE("Force feedback: scaled, clamped to the device's maximum, zero while decoupled") {
  ForceFeedbackParams p;
  p.scale = 0.5;
  p.max_force = 10.0;
  ForceFeedback ff(p);
  const Vector3d f(3.0, -4.0, 0.0);  // 5 N
  CHECK((ff.update(f, true) - 0.5 * f).norm() < 1e-15);
  CHECK_FALSE(ff.saturated());
  CHECK(ff.update(f, false).norm() == 0.0);  // decoupled: the doctor feels nothing

  // 30 N scaled to 15 N: clamped to 10 N along the same direction.
  const Vector3d big(0.0, 18.0, -24.0);
  const Vector3d& out = ff.update(big, true);
  CHECK(out.norm() == Approx(10.0));
  CHECK((out.normalized() - big.normalized()).norm() < 1e-15);
  CHECK(ff.saturated());
  CHECK(ff.saturatedTicks() == 1);

  CHECK(ff.update(Vector3d(std::nan(""), 0, 0), true).norm() == 0.0);
  CHECK(ff.rejectedInputs() == 1);
}

TEST_CASE("Force feedback rejects bad parameters and allocates nothing") {
  ForceFeedbackParams p;
  p.max_force = 0.0;
  CHECK_THROWS_WITH(ForceFeedback(p),
                    Contains("ForceFeedbackParams: max_force: expected > 0 N, got 0"));
  p = ForceFeedbackParams{};
  p.scale = -1.0;
  CHECK_THROWS_WITH(ForceFeedback(p),
                    Contains("ForceFeedbackParams: scale: expected >= 0, got -1"));

  ForceFeedback ff;
  Vector3d sum = Vector3d::Zero();
  test::AllocationCounter counter;
  for (int n = 0; n < 1000; ++n) sum += ff.update(Vector3d(0.02 * n, 0, 1), n % 3 != 0);
  CHECK(counter.count() == 0);
  CHECK(sum.allFinite());
}
