#include "exam_window.hpp"

#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <stdexcept>

namespace remedi::bench {

std::string projectRoot() {
  // REMEDI_ROOT (as for `remedi`) lets a binary run on another tree's models and scenarios:
  // scripts/bench.sh compares builds on their own trees.
  const char* root = std::getenv("REMEDI_ROOT");
  return root && root[0] ? root : REMEDI_BENCH_ROOT;
}

void PlantState::save(const mjModel* m, const mjData* d) {
  time = d->time;
  qpos.assign(d->qpos, d->qpos + m->nq);
  qvel.assign(d->qvel, d->qvel + m->nv);
  act.assign(d->act, d->act + m->na);
  qacc_warmstart.assign(d->qacc_warmstart, d->qacc_warmstart + m->nv);
}

void PlantState::restore(const mjModel* m, mjData* d) const {
  d->time = time;
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = qpos[static_cast<std::size_t>(i)];
  for (int i = 0; i < m->nv; ++i) {
    d->qvel[i] = qvel[static_cast<std::size_t>(i)];
    d->qacc_warmstart[i] = qacc_warmstart[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < m->na; ++i) d->act[i] = act[static_cast<std::size_t>(i)];
}

namespace {
std::int64_t nanosBetween(std::chrono::steady_clock::time_point a,
                          std::chrono::steady_clock::time_point b) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
}
}  // namespace

// The simulated board behind the seam, recording and timing what passes.
class ExamWindow::Board : public hal::JointsController {
 public:
  Board(ExamWindow& w) : w_(w) {}
  hal::HalStatus configure() override { return w_.sim_board_.configure(); }
  hal::HalStatus activate() override { return w_.sim_board_.activate(); }
  hal::HalStatus deactivate() override { return w_.sim_board_.deactivate(); }
  hal::HalStatus read(hal::JointsState& state) override {
    using clock = std::chrono::steady_clock;
    clock::time_point t_in{};
    if (w_.timing_) {
      t_in = clock::now();
      if (w_.have_mark_) w_.stages_.after.push_back(nanosBetween(w_.mark_, t_in));
    }
    const hal::HalStatus status = w_.sim_board_.read(state);
    if (w_.recording_) {
      w_.states_.push_back(state);
      w_.statuses_.push_back(status);
    }
    if (w_.timing_) {
      w_.mark_ = clock::now();
      w_.have_mark_ = true;
      w_.stages_.read.push_back(nanosBetween(t_in, w_.mark_));
    }
    return status;
  }
  hal::HalStatus write(const hal::JointsCommand& command) override {
    using clock = std::chrono::steady_clock;
    clock::time_point t_in{};
    if (w_.timing_) {
      t_in = clock::now();
      w_.stages_.pc.push_back(nanosBetween(w_.mark_, t_in));
    }
    const hal::HalStatus status = w_.sim_board_.write(command);
    if (w_.recording_) {
      w_.commands_.push_back(command);
      const mjModel* m = w_.plant_.model();
      const mjData* d = w_.plant_.data();
      StepInputs in;
      for (int i = 0; i < kNumJoints; ++i) in.ctrl[static_cast<std::size_t>(i)] = d->ctrl[i];
      const int probe = w_.plant_.id(mjOBJ_BODY, "probe");
      for (int i = 0; i < 6; ++i)
        in.xfrc_probe[static_cast<std::size_t>(i)] = d->xfrc_applied[6 * probe + i];
      in.skin_height[0] = m->geom_size[3 * w_.plant_.id(mjOBJ_GEOM, "abdomen") + 2];
      in.skin_height[1] = m->geom_size[3 * w_.plant_.id(mjOBJ_GEOM, "chest") + 2];
      w_.inputs_.push_back(in);
    }
    if (w_.timing_) {
      w_.mark_ = clock::now();
      w_.stages_.board.push_back(nanosBetween(t_in, w_.mark_));
    }
    return status;
  }

 private:
  ExamWindow& w_;
};

// The scenario's stimuli of the plant (inputs, the assistant's push) and its ground truth.
class ExamWindow::Side : public scenarios::PlantSide {
 public:
  Side(ExamWindow& w) : w_(w) {}
  void setDigitalInput(std::uint32_t bit, bool on) override {
    w_.sim_board_.setDigitalInput(bit, on);
  }
  void setPush(const Vector3d& f_S0) override { w_.tissue_.setPush(f_S0); }
  void groundTruth(scenarios::GroundTruth& out) const override {
    const sim::ContactTruth& c = w_.tissue_.truth();
    out.fc_S0 = c.f_S0;
    out.indent = c.in_contact ? c.indentation : 0.0;
  }

 private:
  ExamWindow& w_;
};

namespace {
scenarios::Scenario loadExam(int decimate) {
  scenarios::LoadOptions load;
  load.root = projectRoot();
  scenarios::Scenario sc =
      scenarios::loadScenario(projectRoot() + "/scenarios/abdominal_exam.yaml", load);
  sc.decimate = decimate > 0 ? decimate : INT_MAX;  // INT_MAX: only the row of t = 0
  return sc;
}
}  // namespace

ExamWindow::ExamWindow(double t0, int decimate, scenarios::LogThread log_thread)
    : sc_(loadExam(decimate)),
      plant_(sc_.scene_path),
      tissue_(plant_, sc_.patient),
      sim_board_(plant_, *sc_.model, sc_.firmware, sc_.plant, sc_.seed) {
  sim_board_.reset(sc_.q0, sc_.initial != scenarios::InitialCondition::kPowerOff);
  board_ = std::make_unique<Board>(*this);
  side_ = std::make_unique<Side>(*this);
  char dir[] = "/tmp/remedi_bench_XXXXXX";
  if (!mkdtemp(dir)) throw std::runtime_error("mkdtemp failed");
  out_dir_ = dir;
  scenarios::RunOptions options;
  options.out_dir = out_dir_;
  options.log_thread = log_thread;
  run_ = std::make_unique<scenarios::ScenarioRun>(sc_, *board_, side_.get(), options);
  // As runLoop() does: the board configured and activated before the run starts (without
  // it every read fails and the window's ticks do nothing).
  if (board_->configure() != hal::HalStatus::kOk || board_->activate() != hal::HalStatus::kOk)
    throw std::runtime_error("the simulated board could not be configured and activated");
  run_->start();
  if (!tick()) throw std::runtime_error("the examination did not start");
  const auto ticks = static_cast<std::int64_t>(t0 / plant_.timestep() + 0.5);
  for (std::int64_t k = 1; k < ticks; ++k) tick();
  // A window where the probe is not on the abdomen measures something else.
  if (plant_.data()->ncon == 0 && !tissue_.truth().in_contact)
    throw std::runtime_error("the examination window has the probe off the skin");
}

bool ExamWindow::tick() {
  const bool more = run_->tick();
  ++next_tick_;
  if (recording_) {
    const scenarios::TeleopDriver* teleop = run_->armDriver()->teleop();
    const std::span<const MasterMessage> arrived =
        teleop ? teleop->arrived() : std::span<const MasterMessage>{};
    masters_.emplace_back(arrived.begin(), arrived.end());
  }
  return more;
}

ExamWindow::~ExamWindow() {
  run_.reset();
  std::error_code ec;
  std::filesystem::remove_all(out_dir_, ec);
}

}  // namespace remedi::bench
