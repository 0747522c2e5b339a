#include "remedi/report/replay.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace remedi::report {
namespace {

constexpr double kPosScale = 1e4;    // 0.1 mm
constexpr double kQuatScale = 1e4;   // 1e-4
constexpr double kForceScale = 100;  // 0.01 N

const char* geomTypeName(int type) {
  switch (type) {
    case mjGEOM_PLANE:
      return "plane";
    case mjGEOM_SPHERE:
      return "sphere";
    case mjGEOM_CAPSULE:
      return "capsule";
    case mjGEOM_ELLIPSOID:
      return "ellipsoid";
    case mjGEOM_CYLINDER:
      return "cylinder";
    case mjGEOM_BOX:
      return "box";
    default:
      return nullptr;  // meshes and height fields: not drawn
  }
}

double round4(double v) {
  return std::round(v * 1e4) / 1e4;
}

}  // namespace

struct Replay::Impl {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::array<int, 7> qpos_adr{};
  int tip_site = -1;
  std::vector<int> moving;                        // bodies that move with the joints
  std::vector<std::int64_t> poses, tips, forces;  // quantised, per frame (delta-coded later)
  ReplayOptions opt;
  std::array<bool, 7> latched{};
  std::array<double, 7> prev_q{};
  bool have_prev = false;
  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

Replay::Replay(const ReplayOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.opt = options;
  char error[1000] = "";
  s.m = mj_loadXML(options.scene_path.c_str(), nullptr, error, sizeof error);
  if (!s.m) {
    throw std::runtime_error(options.scene_path + ": expected the MJCF scene of the arm, got " +
                             (error[0] ? std::string(error) : std::string("no readable file")));
  }
  s.d = mj_makeData(s.m);
  for (int i = 0; i < 7; ++i) {
    const std::string name = "joint" + std::to_string(i + 1);
    const int j = mj_name2id(s.m, mjOBJ_JOINT, name.c_str());
    if (j < 0) {
      throw std::runtime_error(options.scene_path +
                               ": expected the arm's joints joint1..joint7, "
                               "got no " +
                               name);
    }
    s.qpos_adr[static_cast<std::size_t>(i)] = s.m->jnt_qposadr[j];
  }
  s.tip_site = mj_name2id(s.m, mjOBJ_SITE, "tip");
  for (int b = 1; b < s.m->nbody; ++b) {
    if (s.m->body_weldid[b] != 0) s.moving.push_back(b);
  }
  const double duration_s = static_cast<double>(options.t_end_ms) / 1000.0;
  fps_ = options.fps;
  if (duration_s * fps_ + 1 > static_cast<double>(options.max_frames)) {
    fps_ = static_cast<double>(options.max_frames - 1) / duration_s;
  }
  q_.fill(0.0);
}

Replay::~Replay() = default;

void Replay::addRow(std::int64_t t_ms, const std::array<double, 7>& q_log,
                    const std::array<double, 3>& fc) {
  Impl& s = *impl_;
  // Unhomed: the encoders count from power-up, so the arm is at q_start + q_log until a
  // joint's offset latches, which shows as a jump of the logged angle by q_start.
  for (std::size_t i = 0; i < 7; ++i) {
    if (!s.opt.unhomed || s.latched[i]) {
      q_[i] = q_log[i];
      continue;
    }
    const double q0 = s.opt.q_start[i];
    if (s.have_prev && std::abs(q0) > 0.01 &&
        std::abs((q_log[i] - s.prev_q[i]) - q0) < 0.25 * std::abs(q0)) {
      s.latched[i] = true;
      q_[i] = q_log[i];
    } else {
      q_[i] = q0 + q_log[i];
    }
  }
  s.prev_q = q_log;
  s.have_prev = true;
  // Frames due at or before this row (a decimated log repeats its rows).
  while (static_cast<double>(frames_) * 1000.0 / fps_ <= static_cast<double>(t_ms) + 1e-6) {
    for (std::size_t i = 0; i < 7; ++i) {
      if (std::isfinite(q_[i])) s.d->qpos[s.qpos_adr[i]] = q_[i];
    }
    mj_kinematics(s.m, s.d);
    for (int b : s.moving) {
      for (int k = 0; k < 3; ++k) {
        s.poses.push_back(std::llround(s.d->xpos[3 * b + k] * kPosScale));
      }
      for (int k = 0; k < 4; ++k) {
        s.poses.push_back(std::llround(s.d->xquat[4 * b + k] * kQuatScale));
      }
    }
    for (int k = 0; k < 3; ++k) {
      s.tips.push_back(
          s.tip_site >= 0 ? std::llround(s.d->site_xpos[3 * s.tip_site + k] * kPosScale) : 0);
      s.forces.push_back(std::isfinite(fc[static_cast<std::size_t>(k)])
                             ? std::llround(fc[static_cast<std::size_t>(k)] * kForceScale)
                             : 0);
    }
    ++frames_;
  }
}

std::array<double, 7> Replay::effortLimits() const {
  const Impl& s = *impl_;
  std::array<double, 7> limits;
  limits.fill(std::nan(""));
  for (int a = 0; a < s.m->nu; ++a) {
    if (s.m->actuator_trntype[a] != mjTRN_JOINT || !s.m->actuator_ctrllimited[a]) continue;
    const int joint = s.m->actuator_trnid[2 * a];
    for (std::size_t i = 0; i < 7; ++i) {
      if (s.m->jnt_qposadr[joint] == s.qpos_adr[i]) {
        limits[i] = std::max(std::abs(s.m->actuator_ctrlrange[2 * a]),
                             std::abs(s.m->actuator_ctrlrange[2 * a + 1]));
      }
    }
  }
  return limits;
}

nlohmann::json Replay::toJson() const {
  const Impl& s = *impl_;
  using nlohmann::json;
  // Static bodies at their pose with the arm at qpos0 (they do not depend on it).
  mjData* d = mj_makeData(s.m);
  mj_forward(s.m, d);  // mj_kinematics does not place the cameras (mj_camlight does)
  json bodies = json::array();
  for (int b = 0; b < s.m->nbody; ++b) {
    const char* name = mj_id2name(s.m, mjOBJ_BODY, b);
    json pose = json::array();
    for (int k = 0; k < 3; ++k) pose.push_back(round4(d->xpos[3 * b + k]));
    for (int k = 0; k < 4; ++k) pose.push_back(round4(d->xquat[4 * b + k]));
    bodies.push_back({{"name", name ? name : ""}, {"pose", pose}});
  }
  json geoms = json::array();
  int skipped = 0;
  double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  for (int g = 0; g < s.m->ngeom; ++g) {
    const char* type = geomTypeName(s.m->geom_type[g]);
    // Groups 0-2 are the ones MuJoCo's viewer shows by default.
    if (!type || s.m->geom_group[g] > 2) {
      ++skipped;
      continue;
    }
    const int mat = s.m->geom_matid[g];
    const float* rgba = mat >= 0 ? s.m->mat_rgba + 4 * mat : s.m->geom_rgba + 4 * g;
    if (rgba[3] <= 0.0f) continue;
    json size = json::array(), pos = json::array(), quat = json::array(), colour = json::array();
    for (int k = 0; k < 3; ++k) size.push_back(round4(s.m->geom_size[3 * g + k]));
    for (int k = 0; k < 3; ++k) pos.push_back(round4(s.m->geom_pos[3 * g + k]));
    for (int k = 0; k < 4; ++k) quat.push_back(round4(s.m->geom_quat[4 * g + k]));
    for (int k = 0; k < 4; ++k) colour.push_back(std::round(rgba[k] * 1000.0) / 1000.0);
    const char* name = mj_id2name(s.m, mjOBJ_GEOM, g);
    geoms.push_back({{"type", type},
                     {"name", name ? name : ""},
                     {"body", s.m->geom_bodyid[g]},
                     {"size", size},
                     {"pos", pos},
                     {"quat", quat},
                     {"rgba", colour}});
    if (s.m->geom_type[g] != mjGEOM_PLANE) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], d->geom_xpos[3 * g + k]);
        hi[k] = std::max(hi[k], d->geom_xpos[3 * g + k]);
      }
    }
  }
  // The camera: the scene's "overview" if it has one (else its first), looking at the
  // middle of the geoms' extent.
  json camera;
  const double centre[3] = {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
  int cam = mj_name2id(s.m, mjOBJ_CAMERA, "overview");
  if (cam < 0 && s.m->ncam > 0) cam = 0;
  if (cam >= 0) {
    const double* p = d->cam_xpos + 3 * cam;
    const double* R = d->cam_xmat + 9 * cam;
    const double fwd[3] = {-R[2], -R[5], -R[8]};  // a camera looks along its -z axis
    const double dist = std::max(0.2, (centre[0] - p[0]) * fwd[0] + (centre[1] - p[1]) * fwd[1] +
                                          (centre[2] - p[2]) * fwd[2]);
    camera = {{"pos", {round4(p[0]), round4(p[1]), round4(p[2])}},
              {"target",
               {round4(p[0] + dist * fwd[0]), round4(p[1] + dist * fwd[1]),
                round4(p[2] + dist * fwd[2])}},
              {"fovy", s.m->cam_fovy[cam]}};
  } else {
    camera = {{"pos", {centre[0] + 2, centre[1] + 2, centre[2] + 1.5}},
              {"target", {centre[0], centre[1], centre[2]}},
              {"fovy", 45}};
  }
  mj_deleteData(d);
  // Frames, delta-coded against the previous frame: a resting arm costs one digit a value.
  auto delta = [](const std::vector<std::int64_t>& v, std::size_t stride) {
    json out = json::array();
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(i < stride ? v[i] : v[i] - v[i - stride]);
    return out;
  };
  const std::size_t stride = 7 * s.moving.size();
  return {{"bodies", bodies},
          {"geoms", geoms},
          {"skipped_geoms", skipped},
          {"camera", camera},
          {"moving", s.moving},
          {"frames",
           {{"fps", fps_},
            {"count", frames_},
            {"pos_scale", kPosScale},
            {"quat_scale", kQuatScale},
            {"force_scale", kForceScale},
            {"poses", delta(s.poses, stride)},
            {"tip", delta(s.tips, 3)},
            {"fc", delta(s.forces, 3)}}}};
}

}  // namespace remedi::report
