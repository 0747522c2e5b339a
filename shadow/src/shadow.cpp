#include "remedi/shadow/shadow.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <mujoco/mujoco.h>

#include "remedi/shadow/firmware_twin.hpp"
#include "remedi/sim/plant.hpp"

namespace remedi::shadow {

namespace {

constexpr double kGravity = 9.81;  // [m/s^2]
constexpr int kCollision = 0, kPayload = 1, kFriction = 2, kEncoder = 3, kDrive = 4;

bool allFinite(const Vector7d& v) {
  return v.allFinite();
}

bool usable(const hal::mirror::TickInfo& m) {
  const hal::JointsState& s = m.state;
  if (m.read_status != hal::HalStatus::kOk) return false;
  if (!allFinite(s.q_s) || !allFinite(s.dq_s) || !allFinite(s.tau_d)) return false;
  for (int j = 0; j < kNumJoints; ++j) {
    const std::uint16_t f = s.joint_flags[static_cast<std::size_t>(j)];
    if (!(f & joint_flags::kHomed) || !(f & joint_flags::kEnabled) ||
        (f & joint_flags::kBrakeEngaged) || (f & joint_flags::kAnyFault)) {
      return false;
    }
  }
  return s.ft.status == 0 && s.ft.wrench_ft.allFinite();
}

}  // namespace

std::array<double, 3> observerGains(double omega, double dt) {
  // Per joint, in units of the joint's inertia: q+ = q + dt v + dt^2 a, v+ = v + dt a, with
  // a = d (the disturbance, constant between steps). Measured: q. The estimator corrects
  // the prediction with L (y - C A x); its error follows (I - L C) A, whose characteristic
  // polynomial is affine in L: solved for (z - z0)^3, z0 = exp(-omega dt).
  Eigen::Matrix3d A;
  A << 1.0, dt, dt * dt, 0.0, 1.0, dt, 0.0, 0.0, 1.0;
  const Eigen::RowVector3d CA = A.row(0);
  auto coeffs = [&](const Eigen::Vector3d& L) {
    const Eigen::Matrix3d F = A - L * CA;
    const double tr = F.trace();
    return Eigen::Vector3d(-tr, 0.5 * (tr * tr - (F * F).trace()), -F.determinant());
  };
  const double z0 = std::exp(-omega * dt);
  const Eigen::Vector3d want(-3.0 * z0, 3.0 * z0 * z0, -z0 * z0 * z0);
  const Eigen::Vector3d c0 = coeffs(Eigen::Vector3d::Zero());
  Eigen::Matrix3d G;
  for (int i = 0; i < 3; ++i) G.col(i) = coeffs(Eigen::Vector3d::Unit(i)) - c0;
  const Eigen::Vector3d L = G.fullPivLu().solve(want - c0);
  // L is for the state (q, v, a): q += L0 e, v += L1 e, a += L2 e, i.e. with a = d / M:
  // gains (L0, L1 dt, L2 dt^2) on e, e / dt and M e / dt^2.
  return {L[0], L[1] * dt, L[2] * dt * dt};
}

Shadow::Shadow(const ShadowConfig& config) : config_(config) {
  sim::installMujocoWarningHandler();
  plant_ = std::make_unique<sim::Plant>(config_.scene_path);
  const mjModel* m = plant_->model();
  for (int j = 0; j < kNumJoints; ++j) {
    const int jid = plant_->id(mjOBJ_JOINT, "joint" + std::to_string(j + 1));
    qadr_[static_cast<std::size_t>(j)] = m->jnt_qposadr[jid];
    dadr_[static_cast<std::size_t>(j)] = m->jnt_dofadr[jid];
    cpr_[static_cast<std::size_t>(j)] = sim::countsPerRad(config_.plant, j);
  }
  probe_body_ = plant_->id(mjOBJ_BODY, "probe");
  ft_site_ = plant_->id(mjOBJ_SITE, "ft");
  probe_mass0_ = m->body_mass[probe_body_];
  for (int i = 0; i < 3; ++i) {
    probe_com0_[i] = m->body_ipos[3 * probe_body_ + i];
    probe_inertia0_[i] = m->body_inertia[3 * probe_body_ + i];
  }
  vec_nv_.assign(static_cast<std::size_t>(m->nv), 0.0);
  out_nv_.assign(static_cast<std::size_t>(m->nv), 0.0);
  gain_ = observerGains(config_.params.omega, plant_->timestep());
  if (config_.model) twin_ = std::make_unique<FirmwareTwin>(config_.model, config_.firmware);
  alarms_.reserve(64);
  resyncs_.reserve(64);
}

Shadow::~Shadow() = default;

std::uint64_t Shadow::firmwareSyncs() const {
  return twin_ ? twin_->syncCount() : 0;
}

void Shadow::onStart(const hal::mirror::StartInfo& start) {
  start_ = start;
  have_start_ = true;
}

bool Shadow::handLead(double t) const {
  for (const auto& [from, to] : config_.hand_lead) {
    if (t >= from && t < to) return true;
  }
  return false;
}

void Shadow::setModelTool(double mass, const Vector3d& com_ft) {
  // As the simulated plant mounts a tool (scenarios/src/runner_world.cpp): the probe body's
  // frame is the F/T frame, the inertia keeps its shape, scaled by the mass. The scenario
  // format bounds mass (0, 5] kg and com, so this does not throw.
  plant_->setBodyInertia(probe_body_, mass, com_ft, probe_inertia0_ * (mass / probe_mass0_));
}

void Shadow::restartObservation() {
  e_last_.setZero();
  was_settled_ = false;
  observing_ticks_ = 0;
  r_.setZero();
  fric_.setZero();
  moving_ticks_.fill(0);
  collision_count_ = 0;
  encoder_quiet_until_ = 0;
  have_ft_free_ = false;
  payload_filt_.setZero();
  payload_hold_ = 0;
}

void Shadow::resync(const hal::mirror::TickInfo& tick, const char* reason, std::uint64_t lost) {
  Resync r;
  r.t = tick.t;
  r.tick = tick.tick;
  r.reason = reason;
  r.lost = lost;
  if (resyncs_.size() < kMaxListed) resyncs_.push_back(r);
  resync_count_ += 1;
  have_prev_ = false;
  observing_ticks_ = -1;
  if (twin_) twin_->desync();
}

void Shadow::raise(const hal::mirror::TickInfo& tick, const char* kind, int joint, int link,
                   double residual, double threshold, const char* unit, double estimate) {
  Alarm a;
  a.t = tick.t;
  a.tick = tick.tick;
  a.kind = kind;
  a.joint = joint;
  a.link = link;
  a.residual = residual;
  a.threshold = threshold;
  a.unit = unit;
  a.estimate = estimate;
  if (alarms_.size() < kMaxListed) alarms_.push_back(a);
  alarm_count_ += 1;
}

bool Shadow::onTick(const hal::mirror::TickInfo& tick, Residuals& out) {
  const ShadowParams& P = config_.params;
  received_ += 1;
  if (!have_run_ || tick.run_id != run_id_) {
    const bool other = have_run_;
    have_run_ = true;
    run_id_ = tick.run_id;
    tared_ = false;
    tare_n_ = 0;
    tare_sum_.setZero();
    latched_ = {};
    quiet_ = {};
    if (next_tool_ > 0) setModelTool(probe_mass0_, probe_com0_);  // a new run: the MJCF's probe
    next_tool_ = 0;
    resync(tick, other ? "new_run" : (tick.tick == 0 ? "start" : "late_start"), tick.tick);
  } else if (have_prev_ && tick.tick != prev_.tick + 1) {
    if (tick.tick <= prev_.tick) return false;  // a duplicate or a reordered datagram
    const std::uint64_t lost = tick.tick - prev_.tick - 1;
    lost_total_ += lost;
    resync(tick, "lost", lost);
  }
  // Declared tool changes up to this tick (all of them for a shadow that starts late).
  while (next_tool_ < config_.tools.size() && tick.t >= config_.tools[next_tool_].t) {
    setModelTool(config_.tools[next_tool_].mass, config_.tools[next_tool_].com_ft);
    ++next_tool_;
  }
  out = Residuals{};
  out.tick = tick.tick;
  out.t = tick.t;
  out.tau_fw.setConstant(std::numeric_limits<double>::quiet_NaN());
  const double dt = plant_->timestep();
  const hal::JointsState& s1 = tick.state;
  // The drives' current loop, as the board's (models/plant.yaml current_time_constant): the
  // torque applied during the period that ended with this state is the lagged demand.
  const double a = config_.plant.current_time_constant > 0.0
                       ? 1.0 - std::exp(-dt / config_.plant.current_time_constant)
                       : 1.0;
  Vector7d demand;
  for (int j = 0; j < kNumJoints; ++j) {
    const bool on = (s1.joint_flags[static_cast<std::size_t>(j)] & joint_flags::kEnabled) != 0;
    demand[j] = on && std::isfinite(s1.tau_d[j]) ? s1.tau_d[j] : 0.0;
  }
  if (!have_prev_) {
    tau_current_ = demand;
    prev_ = tick;
    have_prev_ = true;
    observing_ticks_ = -1;
    return true;
  }
  tau_current_ += a * (demand - tau_current_);
  const hal::JointsState& s0 = prev_.state;
  out.hand_lead = handLead(prev_.t);

  if (!usable(prev_) || !usable(tick)) {
    observing_ticks_ = -1;  // homing, drives off, brakes on, a fault: nothing to compare
    if (twin_) twin_->desync();
    drive_count_.fill(0);
    prev_ = tick;
    return true;
  }
  if (twin_) checkFirmware(tick, out);
  if (observing_ticks_ < 0) {
    restartObservation();
    q_hat_ = s0.q_s;  // the observer starts from the measurement
    v_hat_ = s0.dq_s;
  }

  sim::Plant& plant = *plant_;
  const mjModel* m = plant.model();
  mjData* d = plant.data();
  // The probe's external wrench from the F/T (an input): reading = free reading - E, both
  // in the sensor frame; the free reading from the model's last step.
  Vector6d E_s = Vector6d::Zero();
  if (tared_ && have_ft_free_) E_s = -(s1.ft.wrench_ft - bias_ - ft_free_prev_);
  {
    // To S0 with the sensor's pose of the last step (1 ms old: 1e-3 rad at 1 rad/s).
    Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->site_xmat + 9 * ft_site_);
    const Vector3d p_site(d->site_xpos + 3 * ft_site_);
    const Vector3d p_com(d->xipos + 3 * probe_body_);
    const Vector3d f = R * E_s.head<3>();
    const Vector3d tq = R * E_s.tail<3>() + (p_site - p_com).cross(f);
    for (int k = 0; k < 3; ++k) {
      d->xfrc_applied[6 * probe_body_ + k] = f[k];
      d->xfrc_applied[6 * probe_body_ + 3 + k] = tq[k];
    }
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const auto J = static_cast<std::size_t>(j);
    d->qpos[qadr_[J]] = q_hat_[j];
    d->qvel[dadr_[J]] = v_hat_[j];
    d->qfrc_applied[dadr_[J]] = r_[j];
  }
  Vector7d tau_applied;
  for (int j = 0; j < kNumJoints; ++j) {
    tau_applied[j] =
        std::clamp(tau_current_[j], plant.jointTorqueLower()[j], plant.jointTorqueUpper()[j]);
  }
  plant.setJointTorque(tau_applied);
  plant.step();

  Vector7d q_pred, dq_pred;
  for (int j = 0; j < kNumJoints; ++j) {
    q_pred[j] = d->qpos[qadr_[static_cast<std::size_t>(j)]];
    dq_pred[j] = d->qvel[dadr_[static_cast<std::size_t>(j)]];
  }
  const sim::FtSample reading = plant.ftSample();  // at tick k's state, E applied
  Vector6d ft_free;
  ft_free << reading.force_ft, reading.torque_ft;
  ft_free += E_s;
  ft_free_prev_ = ft_free;
  have_ft_free_ = true;
  // The F/T sample of state k arrives with tick k+1 (the board samples it after its step).
  const Vector6d e_ft = s1.ft.wrench_ft - bias_ - ft_free;
  if (!tared_ && observing_ticks_ >= 20 && !out.hand_lead) {
    // Free space only: a reading further from the model than a sensor's bias can be is a
    // contact (a shadow started late, the probe on the patient): the window starts again.
    // A bias is constant: a window whose force spreads more than tare_spread (a contact
    // coming or going) starts again too.
    const Vector6d diff = s1.ft.wrench_ft - ft_free;
    if (tare_n_ == 0) {
      tare_min_ = tare_max_ = diff.head<3>();
    } else {
      tare_min_ = tare_min_.cwiseMin(diff.head<3>());
      tare_max_ = tare_max_.cwiseMax(diff.head<3>());
    }
    if (diff.head<3>().norm() > P.tare_max_force ||
        (tare_max_ - tare_min_).maxCoeff() > P.tare_spread) {
      tare_n_ = 0;
      tare_sum_.setZero();
    } else {
      tare_sum_ += diff;
      tare_n_ += 1;
    }
    if (tare_n_ >= P.tare_ticks) {
      bias_ = tare_sum_ / static_cast<double>(tare_n_);
      tared_ = true;
    }
  }

  // The innovation: the measured angle minus the predicted one. A jump of the count that no
  // torque explains is an encoder's (checked first: it must not enter the observer).
  Vector7d e = s1.q_s - q_pred;
  out.e_q = e;
  out.e_dq = s1.dq_s - dq_pred;
  const bool settled_before = observing_ticks_ > P.settle_ticks && tared_;
  if (settled_before) {
    for (int j = 0; j < kNumJoints; ++j) {
      const double c = e[j] * cpr_[static_cast<std::size_t>(j)];
      const double c_last = e_last_[j] * cpr_[static_cast<std::size_t>(j)];
      // A step of the count: the innovation jumps from its noise to above the threshold in
      // one tick (a torque, however large, makes it grow over several).
      if (std::abs(c) > P.encoder_counts && std::abs(c_last) < P.encoder_quiet * P.encoder_counts) {
        raise(tick, "encoder", j + 1, 0, c, P.encoder_counts, "counts", std::round(c));
        e[j] = 0.0;  // the model takes the new zero as it is
        q_pred[j] = s1.q_s[j];
        collision_count_ = 0;
      }
    }
  }
  // The observer (docs/shadow.md): state (q, v, d) per joint, corrected by the innovation
  // with gains placing the error dynamics' three poles at exp(-omega dt); d is the external
  // joint torque, (M + h D) e / dt^2 the torque that one step's innovation stands for.
  e_last_ = out.e_q;
  std::fill(vec_nv_.begin(), vec_nv_.end(), 0.0);
  for (int j = 0; j < kNumJoints; ++j) {
    vec_nv_[static_cast<std::size_t>(dadr_[static_cast<std::size_t>(j)])] = e[j];
  }
  mj_mulM(m, d, out_nv_.data(), vec_nv_.data());
  for (int j = 0; j < kNumJoints; ++j) {
    const int dof = dadr_[static_cast<std::size_t>(j)];
    const double Me = out_nv_[static_cast<std::size_t>(dof)] + dt * m->dof_damping[dof] * e[j];
    q_hat_[j] = q_pred[j] + gain_[0] * e[j];
    v_hat_[j] = dq_pred[j] + gain_[1] * e[j] / dt;
    r_[j] += gain_[2] * Me / (dt * dt);
  }
  observing_ticks_ += 1;
  observed_ += 1;
  const bool settled = observing_ticks_ > P.settle_ticks && tared_;
  out.mode = settled ? 2 : 1;

  // F/T in S0 (the sensor's pose at state k: the step's forward pass).
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_k(d->site_xmat + 9 * ft_site_);
  const Vector3d e_f = R_k * e_ft.head<3>();
  payload_filt_ += (dt / P.payload_tau) * (e_f - payload_filt_);
  const double up = payload_filt_.z();
  const double mag = payload_filt_.norm();
  const bool weight_like = up > P.payload_vertical * mag;
  out.contact = out.hand_lead || !tared_ || (mag > P.contact_force && !weight_like) ||
                e_f.norm() > 10.0 * P.contact_force;
  out.e_f_S0 = out.contact ? Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()) : e_f;
  out.r = r_;

  // Friction: the mean of r_j sign(dq_j) over the joint's motion, from the first settled tick
  // on (before it, r still holds the settling or the untared F/T's contact).
  if (settled && !was_settled_) {
    fric_.setZero();
    moving_ticks_.fill(0);
  }
  was_settled_ = settled;
  for (int j = 0; j < kNumJoints && settled; ++j) {
    const double v = v_hat_[j];
    if (std::abs(v) > P.friction_velocity) {
      fric_[j] += (dt / P.friction_tau) * (r_[j] * (v > 0 ? 1.0 : -1.0) - fric_[j]);
      moving_ticks_[static_cast<std::size_t>(j)] += 1;
    }
  }
  out.fric = fric_;

  if (settled) {
    for (int j = 0; j < kNumJoints; ++j) {
      max_r_[j] = std::max(max_r_[j], std::abs(r_[j]));
      max_eq_counts_[j] =
          std::max(max_eq_counts_[j], std::abs(out.e_q[j]) * cpr_[static_cast<std::size_t>(j)]);
      if (moving_ticks_[static_cast<std::size_t>(j)] >= P.friction_min_ticks) {
        max_fric_[j] = std::max(max_fric_[j], std::abs(fric_[j]));
      }
    }
    if (!out.hand_lead) max_payload_f_ = std::max(max_payload_f_, weight_like ? up : 0.0);

    // 2. Collision: a sudden external torque on the arm (r beyond its noise).
    if (observing_ticks_ >= encoder_quiet_until_) {
      int over = 0;
      bool strong = false;
      for (int j = 0; j < kNumJoints; ++j) {
        // A joint whose friction was found to have changed is explained by it.
        if (latched_[kFriction][static_cast<std::size_t>(j) + 1]) continue;
        const double x = std::abs(r_[j]) / P.collision_torque[static_cast<std::size_t>(j)];
        if (x > 1.0) over += 1;
        // One joint alone is a collision only when it is not friction's pattern (a torque
        // against the joint's motion).
        const double v = v_hat_[j];
        const bool friction_like = std::abs(v) > P.friction_velocity && r_[j] * v < 0.0;
        if (x > 3.0 && !friction_like) strong = true;
      }
      collision_count_ = (over >= 2 || strong) ? collision_count_ + 1 : 0;
      bool below = true;
      for (int j = 0; j < kNumJoints; ++j) {
        if (std::abs(r_[j]) > 0.5 * P.collision_torque[static_cast<std::size_t>(j)]) below = false;
      }
      rearm(kCollision, 0, below);
      if (collision_count_ >= P.collision_ticks && !latched_[kCollision][0]) {
        // The link (attributeLink): the most distal loaded one.
        const int link = attributeLink();
        latched_[kCollision][0] = true;
        fric_.setZero();  // the collision's torque is not the joints' friction
        raise(tick, "collision", link, link, r_[link - 1],
              P.collision_torque[static_cast<std::size_t>(link - 1)], "N m", 0.0);
      }
    }
    // 3. Payload: a weight under the F/T in free space.
    if (!out.hand_lead && weight_like && up > P.payload_force) {
      payload_hold_ += 1;
    } else {
      payload_hold_ = 0;
    }
    rearm(kPayload, 0, !(weight_like && up > 0.5 * P.payload_force));
    if (payload_hold_ >= P.payload_ticks && !latched_[kPayload][0]) {
      latched_[kPayload][0] = true;
      raise(tick, "payload", 0, kNumJoints, up, P.payload_force, "N", up / kGravity);
    }
    // 4. Friction: a residual of one joint that follows the sign of its velocity.
    if (!latched_[kCollision][0]) {
      for (int j = 0; j < kNumJoints; ++j) {
        const auto J = static_cast<std::size_t>(j);
        const double thr = P.friction_torque[J];
        rearm(kFriction, j + 1, std::abs(fric_[j]) < 0.5 * thr);
        if (moving_ticks_[J] >= P.friction_min_ticks && std::abs(fric_[j]) > thr &&
            !latched_[kFriction][J + 1]) {
          latched_[kFriction][J + 1] = true;
          raise(tick, "friction", j + 1, 0, fric_[j], thr, "N m", -fric_[j]);
        }
      }
    }
  }
  prev_ = tick;
  return true;
}

void Shadow::checkFirmware(const hal::mirror::TickInfo& tick, Residuals& out) {
  // The firmware twin on the board's period that ended with this state: tick k's state and
  // command in, tick k+1's demand out (docs/shadow.md, "The firmware twin").
  const ShadowParams& P = config_.params;
  Vector7d predicted;
  const TwinStatus st = twin_->step(prev_.state, prev_.command, tick.state, predicted);
  if (st != TwinStatus::kCompared) {
    drive_count_.fill(0);
    return;
  }
  fw_compared_ += 1;
  out.tau_fw = tick.state.tau_d - predicted;
  for (int j = 0; j < kNumJoints; ++j) {
    const auto J = static_cast<std::size_t>(j);
    const double res = out.tau_fw[j];
    const double thr = P.drive_torque[J];
    max_fw_[j] = std::max(max_fw_[j], std::abs(res));
    drive_count_[J] = std::abs(res) > thr ? drive_count_[J] + 1 : 0;
    rearm(kDrive, j + 1, std::abs(res) < 0.5 * thr);
    if (drive_count_[J] >= P.drive_ticks && !latched_[kDrive][J + 1]) {
      latched_[kDrive][J + 1] = true;
      raise(tick, "drive", j + 1, 0, res, thr, "N m", predicted[j]);
    }
  }
}

int Shadow::attributeLink() const {
  // A force on link L loads joints 1..L only: the most distal joint whose residual takes part
  // is L's. A force through joint L+1's axis on link L+1 (a hit on its joint housing) loads
  // the same joints, so torques alone cannot tell link L from L+1: both are candidates.
  const ShadowParams& P = config_.params;
  int link = 1;
  for (int j = 0; j < kNumJoints; ++j) {
    if (std::abs(r_[j]) > P.collision_part * P.collision_torque[static_cast<std::size_t>(j)]) {
      link = j + 1;
    }
  }
  return link;
}

void Shadow::rearm(int kind, int joint, bool below) {
  auto& q = quiet_[static_cast<std::size_t>(kind)][static_cast<std::size_t>(joint)];
  auto& l = latched_[static_cast<std::size_t>(kind)][static_cast<std::size_t>(joint)];
  if (!l) return;
  q = below ? q + 1 : 0;
  if (q >= config_.params.rearm_ticks) {
    l = false;
    q = 0;
  }
}

}  // namespace remedi::shadow
