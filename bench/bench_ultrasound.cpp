// One ultrasound image of the abdominal exam's view (models/patient.yaml, the convex probe on
// the abdomen, 15 mm in): the target is <= 3 ms on one core (issue 19), so that a 30 fps video
// costs < 10 % more. BM_UltrasoundMeasure is the log columns' pass (30 Hz in a run).
#include <benchmark/benchmark.h>

#include "exam_window.hpp"

#include "remedi/scenarios/params_yaml.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/ultrasound.hpp"

using namespace remedi;

namespace {

struct View {
  sim::PatientParams patient;
  std::vector<sim::SkinEllipsoid> skins{{Vector3d(0, 0.2, 0), Vector3d(0.17, 0.2, 0.2)},
                                        {Vector3d(0, -0.15, 0), Vector3d(0.19, 0.2, 0.22)}};
  sim::ScanState state;
  View() {
    const std::string file = bench::projectRoot() + "/models/patient.yaml";
    patient = scenarios::loadPatientParams(scenarios::loadYamlFile(file), file);
    state.R_TP.col(0) = Vector3d(0, 0, -1);  // the exam's pose: beams down, array across
    state.R_TP.col(1) = Vector3d(1, 0, 0);
    state.R_TP.col(2) = state.R_TP.col(0).cross(state.R_TP.col(1));
    state.p_TP = Vector3d(-0.024, 0.21, 0.185);
  }
};

}  // namespace

static void BM_UltrasoundImage(benchmark::State& st) {
  View v;
  sim::UltrasoundImager us(v.patient.anatomy, v.patient.imaging, v.patient.imaging.convex, v.skins,
                           1);
  double t = 0.0;
  for (auto _ : st) {
    v.state.breathing = 0.5 + 0.5 * std::sin(t += 0.1);
    us.form(v.state);
    benchmark::DoNotOptimize(us.image().data());
  }
}
BENCHMARK(BM_UltrasoundImage)->Unit(benchmark::kMillisecond);

static void BM_UltrasoundMeasure(benchmark::State& st) {
  View v;
  sim::UltrasoundImager us(v.patient.anatomy, v.patient.imaging, v.patient.imaging.convex, v.skins,
                           1);
  for (auto _ : st) {
    us.measure(v.state);
    benchmark::DoNotOptimize(us.coupled());
  }
}
BENCHMARK(BM_UltrasoundMeasure)->Unit(benchmark::kMillisecond);
