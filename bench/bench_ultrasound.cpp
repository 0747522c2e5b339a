// One ultrasound image of the abdominal exam's view (models/patient.yaml, the convex probe on
// the abdomen, 15 mm in): the target is <= 3 ms on one core (issue 19), so that a 30 fps video
// costs < 10 % more. BM_UltrasoundMeasure is the log columns' pass (30 Hz in a run).
#include <cmath>
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>

#include "exam_window.hpp"

#include "remedi/scenarios/params_yaml.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/ultrasound.hpp"
#include "remedi/sim/ultrasound_plant.hpp"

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

// The log columns' pass over poses of the examination's contact phase: the scan states of
// 60 measurements (every 33 ticks from t = 20 s, as the runner measures them), the skin and
// breathing as sim::scanState() and the tissue's breathing law give them. The probe there
// sees more of the liver than View's pose does, so this is the pass the log pays for.
static void BM_UltrasoundMeasureExam(benchmark::State& st) {
  bench::ExamWindow w(20.0, 0);
  const sim::PatientParams& patient = w.scenario().patient;
  sim::UltrasoundImager us = sim::makeImager(w.plant(), patient, 1);
  std::vector<sim::ScanState> states;
  const mjData* d = w.plant().data();
  const int body = w.plant().id(mjOBJ_BODY, "patient");
  for (int k = 0; k < 60; ++k) {
    for (int n = 0; n < 33; ++n) w.tick();
    const Vector3d p_S0T = Eigen::Map<const Vector3d>(d->xpos + 3 * body);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_S0T(d->xmat + 9 * body);
    const Isometry3d X_S0P = w.plant().X_S0_P();
    sim::ScanState s;
    s.R_TP = R_S0T.transpose() * X_S0P.linear();
    s.p_TP = R_S0T.transpose() * (X_S0P.translation() - p_S0T);
    s.skin_rise =
        0.5 * patient.breathing_amplitude *
        (1.0 - std::cos(2.0 * std::numbers::pi * patient.breathing_rate * w.plant().time()));
    s.breathing =
        patient.breathing_amplitude > 0.0 ? s.skin_rise / patient.breathing_amplitude : 0.0;
    states.push_back(s);
  }
  std::size_t k = 0;
  for (auto _ : st) {
    us.measure(states[k]);
    benchmark::DoNotOptimize(us.coupled());
    k = k + 1 < states.size() ? k + 1 : 0;
  }
  double coupled = 0.0;
  for (const sim::ScanState& s : states) coupled += (us.measure(s), us.coupled());
  st.counters["coupled"] = coupled / double(states.size());
}
BENCHMARK(BM_UltrasoundMeasureExam)->Unit(benchmark::kMillisecond);
