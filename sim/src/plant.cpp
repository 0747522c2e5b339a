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

// mj_sensorAcc of MuJoCo 2.2.2 for a model whose acceleration-stage sensors are force and
// torque sensors on sites of one body without children (the F/T sensor): mj_sensorAcc runs
// mj_rnePostConstraint, the accelerations (cacc) and the interaction and external forces
// (cfrc_int, cfrc_ext) of every body, for them; these read cfrc_int of that body only. This
// computes what that reading depends on, with the same calls and the same arithmetic in the
// same order (read from libmujoco.so.2.2.2's code): cacc along the body's chain from the world,
// cfrc_ext of the body (its applied force, then its contacts in their order), cfrc_int of the
// body, then each sensor as mj_sensorAcc transforms it. The other bodies' cacc, cfrc_int and
// cfrc_ext are not computed (nothing else in the step or the project reads them). Models
// with other acceleration sensors, a cutoff on them, equality constraints, sensor noise or
// the sensors disabled get mj_sensorAcc.
class FtSensorPath {
 public:
  explicit FtSensorPath(const mjModel* m) {
    if (m->neq != 0) return;
    for (int s = 0; s < m->nsensor; ++s) {
      if (m->sensor_needstage[s] != mjSTAGE_ACC) continue;
      const bool ft = m->sensor_type[s] == mjSENS_FORCE || m->sensor_type[s] == mjSENS_TORQUE;
      if (!ft || m->sensor_objtype[s] != mjOBJ_SITE || m->sensor_cutoff[s] != 0) return;
      const int b = m->site_bodyid[m->sensor_objid[s]];
      if (body_ >= 0 && b != body_) return;
      body_ = b;
      sensors_.push_back(s);
    }
    if (body_ <= 0) return;
    for (int i = 0; i < m->nbody; ++i) {
      if (i != body_ && m->body_parentid[i] == body_) return;  // not a leaf
    }
    for (int b = body_; b > 0; b = m->body_parentid[b]) chain_.insert(chain_.begin(), b);
    supported_ = true;
  }

  void sensorAcc(const mjModel* m, mjData* d) const {
    if (!supported_ || mjENABLED(mjENBL_SENSORNOISE)) {
      mj_sensorAcc(m, d);
      return;
    }
    if (mjDISABLED(mjDSBL_SENSOR)) return;
    const int b = body_;
    // The world's acceleration: minus gravity.
    mju_zero(d->cacc, 6);
    if (!mjDISABLED(mjDSBL_GRAVITY)) mju_scl3(d->cacc + 3, m->opt.gravity, -1);
    // The body's external force: the applied one, then its contacts'.
    mjtNum* ext = d->cfrc_ext + 6 * b;
    mju_zero(ext, 6);
    mjtNum cfrc[6], com[6];
    if (!mju_isZero(d->xfrc_applied + 6 * b, 6)) {
      mju_copy3(cfrc, d->xfrc_applied + 6 * b + 3);
      mju_copy3(cfrc + 3, d->xfrc_applied + 6 * b);
      mju_transformSpatial(com, cfrc, 1, d->subtree_com + 3 * m->body_rootid[b], d->xipos + 3 * b,
                           nullptr);
      mju_addTo(ext, com, 6);
    }
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& con = d->contact[i];
      if (con.efc_address < 0) continue;
      const int b1 = m->geom_bodyid[con.geom1], b2 = m->geom_bodyid[con.geom2];
      if (b1 != b && b2 != b) continue;
      mjtNum local[6];
      mj_contactForce(m, d, i, local);
      mju_rotVecMatT(cfrc, local + 3, con.frame);
      mju_rotVecMatT(cfrc + 3, local, con.frame);
      if (b1 == b) {
        mju_transformSpatial(com, cfrc, 1, d->subtree_com + 3 * m->body_rootid[b1], con.pos,
                             nullptr);
        mju_subFrom(ext, com, 6);
      }
      if (b2 == b) {
        mju_transformSpatial(com, cfrc, 1, d->subtree_com + 3 * m->body_rootid[b2], con.pos,
                             nullptr);
        mju_addTo(ext, com, 6);
      }
    }
    // Accelerations down the chain, world first.
    for (int i : chain_) {
      const int dof = m->body_dofadr[i], n = m->body_dofnum[i];
      mjtNum tmp[6];
      mulDofVec(tmp, d->cdof_dot + 6 * dof, d->qvel + dof, n);
      mju_add(d->cacc + 6 * i, d->cacc + 6 * m->body_parentid[i], tmp, 6);
      mulDofVec(tmp, d->cdof + 6 * dof, d->qacc + dof, n);
      mju_addTo(d->cacc + 6 * i, tmp, 6);
    }
    // The body's interaction force (a leaf: nothing from children).
    mjtNum body[6], momentum[6], cross[6];
    mulInertVec(body, d->cinert + 10 * b, d->cacc + 6 * b);
    mulInertVec(momentum, d->cinert + 10 * b, d->cvel + 6 * b);
    crossForce(cross, d->cvel + 6 * b, momentum);
    mju_addTo(body, cross, 6);
    mju_sub(d->cfrc_int + 6 * b, body, ext, 6);
    // The sensors: the wrench at the site, in the site's frame.
    for (int s : sensors_) {
      const int site = m->sensor_objid[s];
      mjtNum w[6];
      mju_transformSpatial(w, d->cfrc_int + 6 * b, 1, d->site_xpos + 3 * site,
                           d->subtree_com + 3 * m->body_rootid[b], d->site_xmat + 9 * site);
      mju_copy3(d->sensordata + m->sensor_adr[s], m->sensor_type[s] == mjSENS_FORCE ? w + 3 : w);
    }
  }

 private:
  // MuJoCo's internal spatial products (engine_util_spatial.c), the same operations in the
  // same order.
  static void mulDofVec(mjtNum* res, const mjtNum* mat, const mjtNum* vec, int n) {
    if (n == 1) {
      mju_scl(res, mat, vec[0], 6);
    } else if (n <= 0) {
      mju_zero(res, 6);
    } else {
      mju_mulMatTVec(res, mat, vec, n, 6);
    }
  }
  static void mulInertVec(mjtNum* res, const mjtNum* i, const mjtNum* v) {
    res[0] = i[0] * v[0] + i[3] * v[1] + i[4] * v[2] - i[8] * v[4] + i[7] * v[5];
    res[1] = i[3] * v[0] + i[1] * v[1] + i[5] * v[2] + i[8] * v[3] - i[6] * v[5];
    res[2] = i[4] * v[0] + i[5] * v[1] + i[2] * v[2] - i[7] * v[3] + i[6] * v[4];
    res[3] = i[8] * v[1] - i[7] * v[2] + i[9] * v[3];
    res[4] = i[6] * v[2] - i[8] * v[0] + i[9] * v[4];
    res[5] = i[7] * v[0] - i[6] * v[1] + i[9] * v[5];
  }
  static void crossForce(mjtNum* res, const mjtNum* v, const mjtNum* f) {
    res[0] = v[1] * f[2] - v[2] * f[1];
    res[1] = v[2] * f[0] - v[0] * f[2];
    res[2] = v[0] * f[1] - v[1] * f[0];
    res[3] = v[1] * f[5] - v[2] * f[4];
    res[4] = v[2] * f[3] - v[0] * f[5];
    res[5] = v[0] * f[4] - v[1] * f[3];
    res[0] += v[4] * f[5] - v[5] * f[4];
    res[1] += v[5] * f[3] - v[3] * f[5];
    res[2] += v[3] * f[4] - v[4] * f[3];
  }

  bool supported_ = false;
  int body_ = -1;
  std::vector<int> sensors_;
  std::vector<int> chain_;  // the body's chain from the world (excluded) down to it
};

// mj_kinematics of MuJoCo 2.2.2 (the calls of libmujoco.so.2.2.2's code, in their order, with
// the same arguments: the same functions on the same numbers give the same bits), except that
// what is welded to the world (the world's geoms, the bed, the patient: 23 of the scene's 39
// geoms) is not placed again while the model's numbers it is placed from (body_pos,
// body_quat, body_ipos, body_iquat of those bodies, geom_pos, geom_quat, site_pos, site_quat
// of their geoms and sites) are those it was placed from: the poses computed then are copied
// back. Models with other joints than hinges, or with mocap bodies, get mj_kinematics.
class StaticPoseCache {
 public:
  explicit StaticPoseCache(const mjModel* m) {
    supported_ = m->nmocap == 0;
    for (int j = 0; j < m->njnt; ++j) supported_ = supported_ && m->jnt_type[j] == mjJNT_HINGE;
    if (!supported_) return;
    fixed_body_.assign(static_cast<std::size_t>(m->nbody), 0);
    for (int b = 0; b < m->nbody; ++b) fixed_body_[index(b)] = m->body_weldid[b] == 0;
    auto spans = [this](int n, const int* body_of) {
      std::vector<Span> out;
      for (int i = 0; i < n; ++i) {
        const bool fixed = fixed_body_[index(body_of ? body_of[i] : i)] != 0;
        if (!fixed) continue;
        if (!out.empty() && out.back().end == i) {
          ++out.back().end;
        } else {
          out.push_back({i, i + 1});
        }
      }
      return out;
    };
    body_spans_ = spans(m->nbody, nullptr);
    geom_spans_ = spans(m->ngeom, m->geom_bodyid);
    site_spans_ = spans(m->nsite, m->site_bodyid);
    auto sized = [](std::vector<mjtNum>& v, int n, int width) {
      v.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(width), 0.0);
    };
    sized(body_pos_, m->nbody, 3);
    sized(body_quat_, m->nbody, 4);
    sized(body_ipos_, m->nbody, 3);
    sized(body_iquat_, m->nbody, 4);
    sized(geom_pos_, m->ngeom, 3);
    sized(geom_quat_, m->ngeom, 4);
    sized(site_pos_, m->nsite, 3);
    sized(site_quat_, m->nsite, 4);
    sized(xpos_, m->nbody, 3);
    sized(xquat_, m->nbody, 4);
    sized(xmat_, m->nbody, 9);
    sized(xipos_, m->nbody, 3);
    sized(ximat_, m->nbody, 9);
    sized(geom_xpos_, m->ngeom, 3);
    sized(geom_xmat_, m->ngeom, 9);
    sized(site_xpos_, m->nsite, 3);
    sized(site_xmat_, m->nsite, 9);
  }

  // mj_kinematics(m, d), the same numbers.
  void kinematics(const mjModel* m, mjData* d) {
    if (!supported_) {
      mj_kinematics(m, d);
      return;
    }
    // The world.
    mju_zero3(d->xpos);
    mju_unit4(d->xquat);
    mju_zero3(d->xipos);
    mju_zero(d->xmat, 9);
    mju_zero(d->ximat, 9);
    d->xmat[0] = d->xmat[4] = d->xmat[8] = 1;
    d->ximat[0] = d->ximat[4] = d->ximat[8] = 1;
    mj_normalizeQuat(m, d->qpos);  // (no mocap quaternions to normalise)
    const bool reuse = saved_ && inputsUnchanged(m);
    if (reuse) restore(d);  // before the moving bodies: a child reads its parent's pose
    for (int i = 1; i < m->nbody; ++i) {
      if (!(reuse && fixed_body_[index(i)])) placeBody(m, d, i);
    }
    for (int i = 1; i < m->nbody; ++i) {
      if (reuse && fixed_body_[index(i)]) continue;
      mj_local2Global(d, d->xipos + 3 * i, d->ximat + 9 * i, m->body_ipos + 3 * i,
                      m->body_iquat + 4 * i, i, m->body_sameframe[i]);
    }
    for (int i = 0; i < m->ngeom; ++i) {
      const int b = m->geom_bodyid[i];
      if (reuse && fixed_body_[index(b)]) continue;
      mj_local2Global(d, d->geom_xpos + 3 * i, d->geom_xmat + 9 * i, m->geom_pos + 3 * i,
                      m->geom_quat + 4 * i, b, m->geom_sameframe[i]);
    }
    for (int i = 0; i < m->nsite; ++i) {
      const int b = m->site_bodyid[i];
      if (reuse && fixed_body_[index(b)]) continue;
      mj_local2Global(d, d->site_xpos + 3 * i, d->site_xmat + 9 * i, m->site_pos + 3 * i,
                      m->site_quat + 4 * i, b, m->site_sameframe[i]);
    }
    if (!reuse) save(m, d);
  }

 private:
  struct Span {  // ids [begin, end), all welded to the world
    int begin, end;
  };
  static std::size_t index(int i) { return static_cast<std::size_t>(i); }

  // Body i (not the world) from its parent's pose and its hinges, as mj_kinematics does it.
  static void placeBody(const mjModel* m, mjData* d, int i) {
    mjtNum xpos[3], xquat[4], vec[3];
    const int parent = m->body_parentid[i];
    mju_rotVecMat(vec, m->body_pos + 3 * i, d->xmat + 9 * parent);
    mju_add3(xpos, d->xpos + 3 * parent, vec);
    mju_mulQuat(xquat, d->xquat + 4 * parent, m->body_quat + 4 * i);
    for (int k = 0; k < m->body_jntnum[i]; ++k) {
      const int j = m->body_jntadr[i] + k;
      const int qadr = m->jnt_qposadr[j];
      mjtNum xaxis[3], xanchor[3], qloc[4], turned[4], arm[3];
      mju_rotVecQuat(xaxis, m->jnt_axis + 3 * j, xquat);
      mju_rotVecQuat(xanchor, m->jnt_pos + 3 * j, xquat);
      mju_addTo3(xanchor, xpos);
      // A hinge: turn about the axis through the anchor.
      mju_axisAngle2Quat(qloc, m->jnt_axis + 3 * j, d->qpos[qadr] - m->qpos0[qadr]);
      mju_mulQuat(turned, xquat, qloc);
      mju_copy4(xquat, turned);
      mju_sub3(vec, xanchor, xpos);
      mju_rotVecQuat(arm, m->jnt_pos + 3 * j, xquat);
      for (int c = 0; c < 3; ++c) xpos[c] = (vec[c] - arm[c]) + xpos[c];
      mju_copy3(d->xanchor + 3 * j, xanchor);
      mju_copy3(d->xaxis + 3 * j, xaxis);
    }
    mju_normalize4(xquat);
    mju_copy4(d->xquat + 4 * i, xquat);
    mju_copy3(d->xpos + 3 * i, xpos);
    mju_quat2Mat(d->xmat + 9 * i, xquat);
  }

  // Entries [span) of a model array (width numbers each) equal the kept ones, bit for bit.
  static bool same(const mjtNum* now, const std::vector<mjtNum>& kept, int width,
                   const std::vector<Span>& spans) {
    for (const Span& s : spans) {
      const auto from = index(s.begin * width);
      if (std::memcmp(now + from, kept.data() + from,
                      sizeof(mjtNum) * index((s.end - s.begin) * width)) != 0) {
        return false;
      }
    }
    return true;
  }
  static void copy(const mjtNum* from, mjtNum* to, int width, const std::vector<Span>& spans) {
    for (const Span& s : spans) {
      const auto at = index(s.begin * width);
      std::memcpy(to + at, from + at, sizeof(mjtNum) * index((s.end - s.begin) * width));
    }
  }

  bool inputsUnchanged(const mjModel* m) const {
    return same(m->body_pos, body_pos_, 3, body_spans_) &&
           same(m->body_quat, body_quat_, 4, body_spans_) &&
           same(m->body_ipos, body_ipos_, 3, body_spans_) &&
           same(m->body_iquat, body_iquat_, 4, body_spans_) &&
           same(m->geom_pos, geom_pos_, 3, geom_spans_) &&
           same(m->geom_quat, geom_quat_, 4, geom_spans_) &&
           same(m->site_pos, site_pos_, 3, site_spans_) &&
           same(m->site_quat, site_quat_, 4, site_spans_);
  }

  void save(const mjModel* m, const mjData* d) {
    copy(m->body_pos, body_pos_.data(), 3, body_spans_);
    copy(m->body_quat, body_quat_.data(), 4, body_spans_);
    copy(m->body_ipos, body_ipos_.data(), 3, body_spans_);
    copy(m->body_iquat, body_iquat_.data(), 4, body_spans_);
    copy(m->geom_pos, geom_pos_.data(), 3, geom_spans_);
    copy(m->geom_quat, geom_quat_.data(), 4, geom_spans_);
    copy(m->site_pos, site_pos_.data(), 3, site_spans_);
    copy(m->site_quat, site_quat_.data(), 4, site_spans_);
    copy(d->xpos, xpos_.data(), 3, body_spans_);
    copy(d->xquat, xquat_.data(), 4, body_spans_);
    copy(d->xmat, xmat_.data(), 9, body_spans_);
    copy(d->xipos, xipos_.data(), 3, body_spans_);
    copy(d->ximat, ximat_.data(), 9, body_spans_);
    copy(d->geom_xpos, geom_xpos_.data(), 3, geom_spans_);
    copy(d->geom_xmat, geom_xmat_.data(), 9, geom_spans_);
    copy(d->site_xpos, site_xpos_.data(), 3, site_spans_);
    copy(d->site_xmat, site_xmat_.data(), 9, site_spans_);
    saved_ = true;
  }

  void restore(mjData* d) const {
    copy(xpos_.data(), d->xpos, 3, body_spans_);
    copy(xquat_.data(), d->xquat, 4, body_spans_);
    copy(xmat_.data(), d->xmat, 9, body_spans_);
    copy(xipos_.data(), d->xipos, 3, body_spans_);
    copy(ximat_.data(), d->ximat, 9, body_spans_);
    copy(geom_xpos_.data(), d->geom_xpos, 3, geom_spans_);
    copy(geom_xmat_.data(), d->geom_xmat, 9, geom_spans_);
    copy(site_xpos_.data(), d->site_xpos, 3, site_spans_);
    copy(site_xmat_.data(), d->site_xmat, 9, site_spans_);
  }

  bool supported_ = false;
  bool saved_ = false;
  std::vector<char> fixed_body_;
  std::vector<Span> body_spans_, geom_spans_, site_spans_;
  // The model's numbers the kept poses were placed from, and those poses: whole arrays as
  // mjModel and mjData hold them, of which only the spans' entries are used.
  std::vector<mjtNum> body_pos_, body_quat_, body_ipos_, body_iquat_, geom_pos_, geom_quat_,
      site_pos_, site_quat_;
  std::vector<mjtNum> xpos_, xquat_, xmat_, xipos_, ximat_, geom_xpos_, geom_xmat_, site_xpos_,
      site_xmat_;
};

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
    : model_(model),
      gate_(std::make_unique<ContactGate>(model)),
      kinematics_(std::make_unique<StaticPoseCache>(model)),
      ft_(std::make_unique<FtSensorPath>(model)),
      source_(source) {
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
      kinematics_(std::move(other.kinematics_)),
      ft_(std::move(other.ft_)),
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

namespace {

// MuJoCo 2.2.2's mj_step1 and mj_step2, stage by stage: the public stage functions they call,
// in their order (read from libmujoco.so.2.2.2's code: mj_step1 = checkPos, checkVel,
// fwdPosition, sensorPos, energyPos, fwdVelocity, sensorVel, energyVel, mjcb_control;
// mj_step2 = fwdActuation, fwdAcceleration, fwdConstraint, sensorAcc, checkAcc, compareFwdInv
// when enabled, mj_Euler), each timer counted as they count it. Left out: mj_camlight (in
// mj_fwdPosition), the cameras' and lights' poses, which nothing in the step reads (no sensor, no
// constraint): whoever draws a frame calls it first (Renderer::drawFrame), from the same
// kinematics. Only for the Euler integrator (the scene's; mj_implicit is not in 2.2.2's API) and
// without a timer callback (mjcb_time: its durations are not reproduced); otherwise Plant::step
// calls mj_step1/2 (or mj_step).
void countTimer(mjData* d, mjtTimer timer) {
  ++d->timer[timer].number;  // its duration adds 0 without mjcb_time
}

void fwdPositionWithoutCameras(const mjModel* m, mjData* d, StaticPoseCache& kinematics) {
  kinematics.kinematics(m, d);
  mj_comPos(m, d);
  mj_tendon(m, d);
  countTimer(d, mjTIMER_POS_KINEMATICS);
  mj_crb(m, d);
  mj_factorM(m, d);
  countTimer(d, mjTIMER_POS_INERTIA);
  mj_collision(m, d);
  countTimer(d, mjTIMER_POS_COLLISION);
  mj_makeConstraint(m, d);
  mj_transmission(m, d);
  countTimer(d, mjTIMER_POS_MAKE);
  mj_projectConstraint(m, d);
  countTimer(d, mjTIMER_POS_PROJECT);
  countTimer(d, mjTIMER_POSITION);
}

void step1WithoutCameras(const mjModel* m, mjData* d, StaticPoseCache& kinematics) {
  mj_checkPos(m, d);
  mj_checkVel(m, d);
  fwdPositionWithoutCameras(m, d, kinematics);
  mj_sensorPos(m, d);
  mj_energyPos(m, d);
  mj_fwdVelocity(m, d);
  mj_sensorVel(m, d);
  mj_energyVel(m, d);
  if (mjcb_control) mjcb_control(m, d);
  countTimer(d, mjTIMER_STEP);  // mj_step1 and mj_step2 count one step together
}

void step2(const mjModel* m, mjData* d, const FtSensorPath& ft) {
  mj_fwdActuation(m, d);
  mj_fwdAcceleration(m, d);
  mj_fwdConstraint(m, d);
  ft.sensorAcc(m, d);
  mj_checkAcc(m, d);
  if (mjENABLED(mjENBL_FWDINV)) mj_compareFwdInv(m, d);
  mj_Euler(m, d);
}

}  // namespace

void Plant::step() {
  gate_->beforeStep(model_, data_);
  // Positions and velocities first, then the hook's forces, then dynamics and integration
  // (without a hook, the same as mj_step for the Euler integrator).
  if (mjcb_time || model_->opt.integrator != mjINT_EULER) {
    if (!hook_) {
      mj_step(model_, data_);
    } else {
      mj_step1(model_, data_);
      hook_->beforeStep(*this);
      mj_step2(model_, data_);
    }
  } else {
    step1WithoutCameras(model_, data_, *kinematics_);
    if (hook_) hook_->beforeStep(*this);
    step2(model_, data_, *ft_);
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
