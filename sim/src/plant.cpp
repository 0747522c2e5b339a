#include "remedi/sim/plant.hpp"

#include <malloc.h>
#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "remedi/controller/param_check.hpp"
#include "remedi/controller/tick.hpp"

namespace remedi::sim {
namespace {

// The handler's record: a count, and the texts of the last kKeptWarnings warnings in fixed
// buffers (the handler runs inside mj_step: it must not allocate), slot number % kKept.
constexpr int kKeptWarnings = 8;
constexpr std::size_t kWarningTextSize = 256;
struct KeptWarning {
  int number = 0;  // 1 for the process's first warning; 0: empty slot
  char text[kWarningTextSize] = "";
};
std::atomic<int> g_warnings{0};
std::mutex g_kept_mutex;
KeptWarning g_kept[kKeptWarnings];

void copyText(const char* from, char* to, std::size_t size) {
  if (size == 0) return;
  std::size_t n = 0;
  for (; from[n] != '\0' && n + 1 < size; ++n) to[n] = from[n];
  to[n] = '\0';
}

void warningHandler(const char* msg) {
  {
    std::lock_guard<std::mutex> lock(g_kept_mutex);
    const int number = g_warnings.load() + 1;
    KeptWarning& k = g_kept[number % kKeptWarnings];
    k.number = number;
    copyText(msg, k.text, sizeof k.text);
    g_warnings.store(number);
  }
  std::fprintf(stderr, "MuJoCo warning: %s\n", msg);
}

const char* kWarningNames[mjNWARNING] = {"inertia",    "contact-full", "constraint-full",
                                         "vgeom-full", "bad-qpos",     "bad-qvel",
                                         "bad-qacc",   "bad-ctrl"};

// MuJoCo's memory, as its own allocator gives it (64-byte aligned, padded to 64 bytes), with
// the large blocks (mjData's buffer and stack, mjModel's buffer) kept for reuse when freed.
// mj_loadXML's compiler makes and frees an mjData of its own: the Plant's mjData then gets
// the same blocks, whose pages are already mapped, instead of faulting in 4.6 MB of buffer
// again (mj_makeData clears it all) and the pages of the stack that the compile touched.
// Pointers this allocator did not give (MuJoCo's default one, before the hooks were set)
// are freed by free(), as MuJoCo's default would.
constexpr std::size_t kBigBlockBytes = std::size_t{1} << 20;
constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
constexpr int kMaxBigBlocks = 64;    // tracked while in use; more are not cached
constexpr int kMaxCachedBlocks = 4;  // kept when freed
struct BigBlock {
  void* p = nullptr;
  std::size_t size = 0;
};
std::mutex g_blocks_mutex;
BigBlock g_live[kMaxBigBlocks];
BigBlock g_cached[kMaxCachedBlocks];

void* mujocoMalloc(std::size_t size) {
  if (size % 64) size += 64 - size % 64;
  if (size == 0) size = 64;
  if (size < kBigBlockBytes) return std::aligned_alloc(64, size);
  std::lock_guard<std::mutex> lock(g_blocks_mutex);
  BigBlock* slot = nullptr;
  for (BigBlock& b : g_live) {
    if (!b.p) {
      slot = &b;
      break;
    }
  }
  if (!slot) return std::aligned_alloc(64, size);  // untracked: freed by free()
  // The smallest cached block that holds it, if it is no more than twice the size.
  BigBlock* best = nullptr;
  for (BigBlock& c : g_cached) {
    if (c.p && c.size >= size && c.size / 2 <= size && (!best || c.size < best->size)) best = &c;
  }
  if (best) {
    *slot = *best;
    *best = BigBlock{};
    return slot->p;
  }
  // Blocks of 2 MB or more on 2 MB boundaries, asked for as transparent huge pages: the
  // buffer that mj_makeData clears then costs a fault per 2 MB instead of one per 4 kB
  // (1130 faults for the scene's 4.6 MB). Where the kernel gives none, the advice is moot.
  void* p = nullptr;
  if (size >= kHugePageBytes) {
    if (::posix_memalign(&p, kHugePageBytes, size) != 0) p = nullptr;
    if (p) (void)::madvise(p, size / kHugePageBytes * kHugePageBytes, MADV_HUGEPAGE);
  } else {
    p = std::aligned_alloc(64, size);
  }
  if (p) *slot = BigBlock{p, size};
  return p;
}

void mujocoFree(void* p) {
  if (!p) return;
  if (malloc_usable_size(p) >= kBigBlockBytes) {
    std::lock_guard<std::mutex> lock(g_blocks_mutex);
    for (BigBlock& b : g_live) {
      if (b.p != p) continue;
      for (BigBlock& c : g_cached) {
        if (!c.p) {
          c = b;
          b = BigBlock{};
          return;
        }
      }
      b = BigBlock{};
      break;
    }
  }
  std::free(p);
}

}  // namespace

void installMujocoWarningHandler() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_warning = warningHandler;
    mju_user_malloc = mujocoMalloc;
    mju_user_free = mujocoFree;
  });
}

int mujocoWarningsSeen() {
  return g_warnings.load();
}

std::string lastMujocoWarning() {
  char text[kWarningTextSize] = "";
  copyMujocoWarning(mujocoWarningsSeen(), text, sizeof text);
  return text;
}

bool copyMujocoWarning(int number, char* out, std::size_t size) {
  std::lock_guard<std::mutex> lock(g_kept_mutex);
  if (number <= 0) return false;
  const KeptWarning& k = g_kept[number % kKeptWarnings];
  if (k.number != number) return false;
  copyText(k.text, out, size);
  return true;
}

namespace {
mjModel* loadModelFile(const std::string& scene_path) {
  installMujocoWarningHandler();
  char error[1000] = "";
  mjModel* model = mj_loadXML(scene_path.c_str(), nullptr, error, sizeof(error));
  if (!model) {
    throw PlantError(scene_path + ": cannot load the MuJoCo scene: " +
                     (error[0] ? std::string(error) : "unknown error"));
  }
  return model;
}
}  // namespace

Plant::Plant(const std::string& scene_path) : Plant(loadModelFile(scene_path), scene_path) {}

Plant Plant::fromXmlString(const std::string& mjcf, const std::string& source) {
  installMujocoWarningHandler();
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const std::string name = "inline_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(mjcf.size())) != 0) {
    throw PlantError(source + ": cannot create MuJoCo's virtual file");
  }
  const int index = mj_findFileVFS(vfs.get(), name.c_str());
  std::memcpy(vfs->filedata[index], mjcf.data(), mjcf.size());
  char error[1000] = "";
  mjModel* model = mj_loadXML(name.c_str(), vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!model) {
    throw PlantError(source + ": cannot load the MuJoCo scene: " +
                     (error[0] ? std::string(error) : "unknown error"));
  }
  return Plant(model, source);
}

Plant::Plant(mjModel* model, const std::string& source)
    : model_(model), gate_(std::make_unique<ContactGate>(model)), source_(source) {
  // One mjData: gravityTorque()'s scratch is made by its first call (a run never calls it;
  // each mjData is 4.6 MB that mj_makeData clears, a page fault per 4 kB).
  data_ = mj_makeData(model_);
  try {
    for (int i = 0; i < kNumJoints; ++i) {
      const std::string n = std::to_string(i + 1);
      const int joint = id(mjOBJ_JOINT, "joint" + n);
      if (model_->jnt_type[joint] != mjJNT_HINGE) {
        throw PlantError(source_ + ": joint 'joint" + n + "': expected a hinge, got another type");
      }
      qpos_adr_[i] = model_->jnt_qposadr[joint];
      dof_adr_[i] = model_->jnt_dofadr[joint];
      actuator_[i] = id(mjOBJ_ACTUATOR, "motor" + n);
      resolveMotor(i, joint);
      frictionloss_[i] = model_->dof_frictionloss[dof_adr_[i]];
      damping_[i] = model_->dof_damping[dof_adr_[i]];
      std::copy_n(model_->dof_solref + mjNREF * dof_adr_[i], mjNREF, solref_[i].begin());
      std::copy_n(model_->dof_solimp + mjNIMP * dof_adr_[i], mjNIMP, solimp_[i].begin());
    }
    site_flange_ = id(mjOBJ_SITE, "flange");
    site_ft_ = id(mjOBJ_SITE, "ft");
    site_tip_ = id(mjOBJ_SITE, "tip");
    sensor_force_adr_ = model_->sensor_adr[id(mjOBJ_SENSOR, "ft_force")];
    sensor_torque_adr_ = model_->sensor_adr[id(mjOBJ_SENSOR, "ft_torque")];
    if (model_->opt.timestep != kTickPeriod_s) {  // the twin is a 1 kHz twin: one step per tick
      int line = 1;
      std::ifstream in(source_);
      for (std::string l; std::getline(in, l); ++line) {
        if (l.find("timestep") != std::string::npos) break;
      }
      if (!in) line = 1;
      char expected[32], got[32];
      std::snprintf(expected, sizeof expected, "%g", kTickPeriod_s);
      std::snprintf(got, sizeof got, "%g", model_->opt.timestep);
      throw PlantError(source_ + ":" + std::to_string(line) + ": option.timestep: expected " +
                       expected + " s (one MuJoCo step per 1 kHz tick), got " + got);
    }
  } catch (...) {
    mj_deleteData(data_);
    mj_deleteModel(model_);
    throw;
  }
  mj_forward(model_, data_);
}

Plant::Plant(Plant&& other) noexcept
    : model_(other.model_),
      data_(other.data_),
      scratch_(other.scratch_),
      hook_(other.hook_),
      gate_(std::move(other.gate_)),
      source_(std::move(other.source_)),
      qpos_adr_(other.qpos_adr_),
      dof_adr_(other.dof_adr_),
      actuator_(other.actuator_),
      tau_lower_(other.tau_lower_),
      tau_upper_(other.tau_upper_),
      site_flange_(other.site_flange_),
      site_ft_(other.site_ft_),
      site_tip_(other.site_tip_),
      frictionloss_(other.frictionloss_),
      damping_(other.damping_),
      solref_(other.solref_),
      solimp_(other.solimp_),
      friction_scale_(other.friction_scale_),
      brake_engaged_(other.brake_engaged_),
      sensor_force_adr_(other.sensor_force_adr_),
      sensor_torque_adr_(other.sensor_torque_adr_) {
  other.model_ = nullptr;
  other.data_ = nullptr;
  other.scratch_ = nullptr;
}

Plant::~Plant() {
  if (scratch_) mj_deleteData(scratch_);
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

int Plant::id(mjtObj type, const std::string& name) const {
  const int index = mj_name2id(model_, type, name.c_str());
  if (index < 0) {
    throw PlantError(source_ + ": '" + name + "': expected this " + mju_type2Str(type) +
                     " in the scene, got none");
  }
  return index;
}

void Plant::reset(const Vector7d& q) {
  mj_resetData(model_, data_);
  for (int i = 0; i < kNumJoints; ++i) data_->qpos[qpos_adr_[i]] = q[i];
  mj_forward(model_, data_);
}

void Plant::resolveMotor(int i, int joint) {
  // setJointTorque() writes torques as controls: the motor must be a plain torque source on
  // its joint, a control of 1 giving 1 N m.
  const int a = actuator_[i];
  const mjtNum* gear = model_->actuator_gear + 6 * a;
  const mjtNum* gain = model_->actuator_gainprm + mjNGAIN * a;
  const mjtNum* bias = model_->actuator_biasprm + mjNBIAS * a;
  const bool direct = model_->actuator_trntype[a] == mjTRN_JOINT &&
                      model_->actuator_trnid[2 * a] == joint && gear[0] == 1.0 &&
                      model_->actuator_dyntype[a] == mjDYN_NONE &&
                      model_->actuator_gaintype[a] == mjGAIN_FIXED && gain[0] == 1.0 &&
                      model_->actuator_biastype[a] == mjBIAS_NONE && bias[0] == 0.0;
  if (!direct) {
    const std::string n = std::to_string(i + 1);
    throw PlantError(source_ + ": actuator 'motor" + n +
                     "': expected a direct torque motor on joint" + n +
                     " (gear 1, gain 1, no bias, no dynamics), got another actuator");
  }
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  if (model_->actuator_ctrllimited[a]) {
    lower = model_->actuator_ctrlrange[2 * a];
    upper = model_->actuator_ctrlrange[2 * a + 1];
  }
  if (model_->actuator_forcelimited[a]) {
    lower = std::max(lower, model_->actuator_forcerange[2 * a]);
    upper = std::min(upper, model_->actuator_forcerange[2 * a + 1]);
  }
  tau_lower_[i] = lower;
  tau_upper_[i] = upper;
}

void Plant::setBodyInertia(int body, double mass, const Vector3d& com_body,
                           const Vector3d& inertia) {
  if (body <= 0 || body >= model_->nbody) {
    throw std::invalid_argument(source_ + ": setBodyInertia: body: expected an id in [1, " +
                                std::to_string(model_->nbody - 1) + "] (not the world), got " +
                                std::to_string(body));
  }
  const std::string where = source_ + ": body '" + mj_id2name(model_, mjOBJ_BODY, body) + "': ";
  if (!(std::isfinite(mass) && mass > 0.0)) {
    throw std::invalid_argument(where + "mass: expected a finite value > 0 kg, got " +
                                paramNumber(mass));
  }
  if (!com_body.allFinite()) {
    throw std::invalid_argument(where + "centre of mass: expected finite values [m], got " +
                                paramNumber(com_body.x()) + ", " + paramNumber(com_body.y()) +
                                ", " + paramNumber(com_body.z()));
  }
  const double a = inertia.x(), b = inertia.y(), c = inertia.z();
  if (!(inertia.allFinite() && a > 0.0 && b > 0.0 && c > 0.0 && a + b >= c && b + c >= a &&
        c + a >= b)) {
    throw std::invalid_argument(where +
                                "inertia: expected finite principal moments > 0 kg m^2 with A + "
                                "B >= C for each pair, got " +
                                paramNumber(a) + ", " + paramNumber(b) + ", " + paramNumber(c));
  }
  model_->body_mass[body] = mass;
  for (int k = 0; k < 3; ++k) {
    model_->body_ipos[3 * body + k] = com_body[k];
    model_->body_inertia[3 * body + k] = inertia[k];
  }
  // The subtree masses as MuJoCo's compiler sums them: leaves first, each into its parent.
  mjtNum* subtree = model_->body_subtreemass;
  for (int i = 0; i < model_->nbody; ++i) subtree[i] = model_->body_mass[i];
  for (int i = model_->nbody - 1; i > 0; --i) subtree[model_->body_parentid[i]] += subtree[i];
}

void Plant::setEllipsoidSize(int geom, const Vector3d& semi_axes) {
  if (geom < 0 || geom >= model_->ngeom || model_->geom_type[geom] != mjGEOM_ELLIPSOID) {
    throw std::invalid_argument(source_ +
                                ": setEllipsoidSize: geom: expected an ellipsoid's id, got " +
                                std::to_string(geom));
  }
  if (!(semi_axes.allFinite() && semi_axes.minCoeff() > 0.0)) {
    throw std::invalid_argument(source_ + ": geom '" + mj_id2name(model_, mjOBJ_GEOM, geom) +
                                "': size: expected finite semi-axes > 0 m, got " +
                                paramNumber(semi_axes.x()) + ", " + paramNumber(semi_axes.y()) +
                                ", " + paramNumber(semi_axes.z()));
  }
  double* size = model_->geom_size + 3 * geom;
  for (int k = 0; k < 3; ++k) size[k] = semi_axes[k];
  model_->geom_rbound[geom] = std::max({size[0], size[1], size[2]});
}

void Plant::setJointTorque(const Vector7d& tau) {
  for (int i = 0; i < kNumJoints; ++i) data_->ctrl[actuator_[i]] = tau[i];
}

void Plant::step() {
  gate_->beforeStep(model_, data_);
  if (!hook_) {
    mj_step(model_, data_);
  } else {
    // Positions and velocities first, then the hook's forces, then dynamics and integration.
    mj_step1(model_, data_);
    hook_->beforeStep(*this);
    mj_step2(model_, data_);
  }
  gate_->afterStep(model_);
}

void Plant::setBrake(int joint, bool engaged, double holding_torque, bool slipping) {
  // A brake is a dry friction of its holding torque. A sound one also makes that friction
  // constraint stiff (time constant two steps, impedance 0.99) so that a sustained load below
  // the holding torque cannot creep through it. It used to be a stiff viscous term
  // (1e6 N m s/rad) instead: integrated implicitly, the velocity stayed stable, but the
  // acceleration stage saw the damping torque explicitly, 1e6 times the residual velocity,
  // and the F/T sensor read its inertial force as a spike of hundreds of newtons on the step
  // the brakes engaged.
  const int dof = dof_adr_[joint];
  brake_engaged_[joint] = engaged;
  model_->dof_frictionloss[dof] = engaged ? holding_torque : jointFrictionLoss(joint);
  model_->dof_damping[dof] = jointDamping(joint);
  const bool grip = engaged && !slipping;
  mjtNum* solref = model_->dof_solref + mjNREF * dof;
  mjtNum* solimp = model_->dof_solimp + mjNIMP * dof;
  for (int k = 0; k < mjNREF; ++k) solref[k] = grip ? kBrakeSolref[k] : solref_[joint][k];
  for (int k = 0; k < mjNIMP; ++k) solimp[k] = grip ? kBrakeSolimp[k] : solimp_[joint][k];
}

void Plant::setFrictionScale(int joint, double scale) {
  friction_scale_[joint] = scale;
  if (brake_engaged_[joint]) return;  // the brake's values until it is released
  const int dof = dof_adr_[joint];
  model_->dof_frictionloss[dof] = jointFrictionLoss(joint);
  model_->dof_damping[dof] = jointDamping(joint);
}

void Plant::placeWorldGeom(int geom, const Vector3d& pos_S0) {
  for (int k = 0; k < 3; ++k) model_->geom_pos[3 * geom + k] = pos_S0[k];
}

Vector7d Plant::q() const {
  Vector7d q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = data_->qpos[qpos_adr_[i]];
  return q;
}

Vector7d Plant::dq() const {
  Vector7d dq;
  for (int i = 0; i < kNumJoints; ++i) dq[i] = data_->qvel[dof_adr_[i]];
  return dq;
}

Isometry3d Plant::sitePose(int site) const {
  Isometry3d X = Isometry3d::Identity();
  X.translation() = Eigen::Map<const Vector3d>(data_->site_xpos + 3 * site);
  // site_xmat is row-major 3x3.
  X.linear() =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data_->site_xmat + 9 * site);
  return X;
}

FtSample Plant::ftSample() const {
  FtSample s;
  s.force_ft = Eigen::Map<const Vector3d>(data_->sensordata + sensor_force_adr_);
  s.torque_ft = Eigen::Map<const Vector3d>(data_->sensordata + sensor_torque_adr_);
  return s;
}

Matrix67d Plant::tipJacobian() const {
  // mj_jacSite writes 3 x nv row-major blocks; the arm's dofs are picked out by address.
  thread_local std::vector<mjtNum> jacp, jacr;
  jacp.resize(3 * model_->nv);
  jacr.resize(3 * model_->nv);
  mj_jacSite(model_, data_, jacp.data(), jacr.data(), site_tip_);
  Matrix67d J;
  for (int r = 0; r < 3; ++r) {
    for (int i = 0; i < kNumJoints; ++i) {
      J(r, i) = jacp[r * model_->nv + dof_adr_[i]];
      J(r + 3, i) = jacr[r * model_->nv + dof_adr_[i]];
    }
  }
  return J;
}

Vector7d Plant::gravityTorque(const Vector7d& q) const {
  if (!scratch_) scratch_ = mj_makeData(model_);
  mj_resetData(model_, scratch_);
  for (int i = 0; i < kNumJoints; ++i) scratch_->qpos[qpos_adr_[i]] = q[i];
  mj_forward(model_, scratch_);
  Vector7d tau;
  for (int i = 0; i < kNumJoints; ++i) tau[i] = scratch_->qfrc_bias[dof_adr_[i]];
  return tau;
}

int Plant::warningCount() const {
  int n = 0;
  for (int i = 0; i < mjNWARNING; ++i) n += data_->warning[i].number;
  return n;
}

std::string Plant::warningSummary() const {
  std::string out;
  for (int i = 0; i < mjNWARNING; ++i) {
    if (data_->warning[i].number == 0) continue;
    if (!out.empty()) out += ", ";
    out += std::string(kWarningNames[i]) + " x" + std::to_string(data_->warning[i].number) +
           " (last info " + std::to_string(data_->warning[i].lastinfo) + ")";
  }
  return out;
}

}  // namespace remedi::sim
