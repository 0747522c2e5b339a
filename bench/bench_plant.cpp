#include <benchmark/benchmark.h>

#include "exam_window.hpp"
#include "remedi/controller/tick.hpp"
#include "remedi/sim/plant.hpp"

using namespace remedi;

// One 1 ms plant step of the full scene, holding the arm with its gravity torque.
static void BM_PlantStep(benchmark::State& state) {
  sim::Plant plant(bench::projectRoot() + "/models/remedi_scene.xml");
  const Vector7d q0 = (Vector7d() << -0.28, 0.33, 0.19, -0.91, 0.07, -1.0, -1.7).finished();
  plant.reset(q0);
  const Vector7d tau = plant.gravityTorque(q0);
  for (auto _ : state) {
    plant.setJointTorque(tau);
    plant.step();
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(kTickPeriod_s * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantStep);
