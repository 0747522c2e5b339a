#include "remedi/sim/contact_gate.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace remedi::sim {
namespace {

// Kept between every bound and the pair's margin: far above the rounding of both this bound
// and MuJoCo's narrow phase (libccd's tolerance included), far below anything that matters.
constexpr double kCushion = 1e-4;  // [m]
// Renew the reference once this much of the budget is used (then up to the rest may pass
// before the next step is checked again against a fresh reference).
constexpr double kRenewAt = 0.5;
// After a renewal that found a pair within reach, the steps run plainly before trying again.
constexpr int kBackoffSteps = 20;

double norm3(double x, double y, double z) {
  return std::sqrt(x * x + y * y + z * z);
}

// A lower bound of the distance from point p (world) to geom g's volume, <= 0 inside it, from
// the pose in d (geom_xpos, geom_xmat) and the sizes in m.
double distanceLowerBound(const mjModel* m, const mjData* d, int g, const double* p) {
  const double* c = d->geom_xpos + 3 * g;
  const double* R = d->geom_xmat + 9 * g;  // row-major, local -> world
  const double w[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
  double l[3];
  for (int i = 0; i < 3; ++i) l[i] = R[i] * w[0] + R[3 + i] * w[1] + R[6 + i] * w[2];
  const double* s = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_PLANE:  // a half-space below the plane's local z
      return l[2];
    case mjGEOM_SPHERE:
      return norm3(l[0], l[1], l[2]) - s[0];
    case mjGEOM_CAPSULE: {
      const double dz = std::max(std::abs(l[2]) - s[1], 0.0);
      return norm3(l[0], l[1], dz) - s[0];
    }
    case mjGEOM_CYLINDER: {
      const double radial = std::sqrt(l[0] * l[0] + l[1] * l[1]) - s[0];
      const double axial = std::abs(l[2]) - s[1];
      if (radial <= 0.0 && axial <= 0.0) return std::max(radial, axial);
      return norm3(std::max(radial, 0.0), std::max(axial, 0.0), 0.0);
    }
    case mjGEOM_BOX: {
      double q[3], outside = 0.0, inside = -mjMAXVAL;
      for (int i = 0; i < 3; ++i) {
        q[i] = std::abs(l[i]) - s[i];
        outside += std::max(q[i], 0.0) * std::max(q[i], 0.0);
        inside = std::max(inside, q[i]);
      }
      return outside > 0.0 ? std::sqrt(outside) : inside;
    }
    case mjGEOM_ELLIPSOID: {
      // |p ./ s| is 1 on the surface and 1/min(s)-Lipschitz: (|p ./ s| - 1) min(s) bounds
      // the distance from below; so does the bounding sphere's.
      const double smax = std::max({s[0], s[1], s[2]}), smin = std::min({s[0], s[1], s[2]});
      const double scaled = norm3(l[0] / s[0], l[1] / s[1], l[2] / s[2]);
      return std::max(norm3(l[0], l[1], l[2]) - smax, (scaled - 1.0) * smin);
    }
    default:  // height fields, meshes: the bounding sphere
      return norm3(w[0], w[1], w[2]) - m->geom_rbound[g];
  }
}

// Entries [span) of an array of `width` numbers each, now and as kept.
template <typename Span>
bool sameSpans(const double* now, const std::vector<double>& kept, int width,
               const std::vector<Span>& spans) {
  for (const Span& s : spans) {
    const auto from = static_cast<std::size_t>(s.begin * width);
    const auto n = static_cast<std::size_t>((s.end - s.begin) * width);
    if (std::memcmp(now + from, kept.data() + from, n * sizeof(double)) != 0) return false;
  }
  return true;
}

template <typename Span>
void keepSpans(const double* now, std::vector<double>& kept, int width,
               const std::vector<Span>& spans) {
  for (const Span& s : spans) {
    const auto from = static_cast<std::size_t>(s.begin * width);
    const auto n = static_cast<std::size_t>((s.end - s.begin) * width);
    std::memcpy(kept.data() + from, now + from, n * sizeof(double));
  }
}

// Runs of consecutive ids among those marked.
template <typename Span>
std::vector<Span> spansOf(const std::vector<char>& marked) {
  std::vector<Span> out;
  for (int i = 0; i < static_cast<int>(marked.size()); ++i) {
    if (!marked[static_cast<std::size_t>(i)]) continue;
    if (!out.empty() && out.back().end == i) {
      ++out.back().end;
    } else {
      out.push_back({i, i + 1});
    }
  }
  return out;
}

bool compatible(const mjModel* m, int g1, int g2) {
  return (m->geom_contype[g1] & m->geom_conaffinity[g2]) ||
         (m->geom_contype[g2] & m->geom_conaffinity[g1]);
}

}  // namespace

ContactGate::ContactGate(const mjModel* m) {
  contact_disabled_by_model_ = (m->opt.disableflags & (mjDSBL_CONTACT | mjDSBL_CONSTRAINT)) != 0;
  bool supported = !contact_disabled_by_model_ && m->npair == 0 && m->nmocap == 0;
  for (int j = 0; j < m->njnt && supported; ++j) supported = m->jnt_type[j] == mjJNT_HINGE;
  if (!supported) return;

  qpos_adr_.resize(static_cast<std::size_t>(m->njnt));
  for (int j = 0; j < m->njnt; ++j) qpos_adr_[static_cast<std::size_t>(j)] = m->jnt_qposadr[j];
  auto moves = [m](int g) { return m->body_weldid[m->geom_bodyid[g]] != 0; };
  std::vector<int> moving_index(static_cast<std::size_t>(m->ngeom), -1),
      static_index(static_cast<std::size_t>(m->ngeom), -1);
  auto movingIndex = [&](int g) {
    int& i = moving_index[static_cast<std::size_t>(g)];
    if (i < 0) {
      Moving mv{g, {}};
      for (int b = m->geom_bodyid[g]; b > 0; b = m->body_parentid[b]) {
        for (int k = 0; k < m->body_jntnum[b]; ++k) mv.joints.push_back(m->body_jntadr[b] + k);
      }
      i = static_cast<int>(moving_.size());
      moving_.push_back(mv);
    }
    return i;
  };
  auto staticIndex = [&](int g) {
    int& i = static_index[static_cast<std::size_t>(g)];
    if (i < 0) {
      StaticGeom s{};
      s.geom = g;
      s.body = m->geom_bodyid[g];
      i = static_cast<int>(statics_.size());
      statics_.push_back(s);
    }
    return i;
  };
  for (int g1 = 0; g1 < m->ngeom; ++g1) {
    for (int g2 = g1 + 1; g2 < m->ngeom; ++g2) {
      const int b1 = m->geom_bodyid[g1], b2 = m->geom_bodyid[g2];
      if (m->body_weldid[b1] == m->body_weldid[b2] || !compatible(m, g1, g2)) continue;
      const bool m1 = moves(g1), m2 = moves(g2);
      if ((m1 && m->geom_type[g1] == mjGEOM_PLANE) || (m2 && m->geom_type[g2] == mjGEOM_PLANE)) {
        return;  // a moving plane has no bounding sphere: not supported
      }
      Pair p{};
      if (m1 && m2) {
        p = {movingIndex(g1), movingIndex(g2), true};
      } else {
        p = {movingIndex(m1 ? g1 : g2), staticIndex(m1 ? g2 : g1), false};
      }
      pairs_.push_back(p);
    }
  }
  std::vector<char> static_geom(static_cast<std::size_t>(m->ngeom), 0),
      static_body(static_cast<std::size_t>(m->nbody), 0);
  for (const StaticGeom& s : statics_) {
    static_geom[static_cast<std::size_t>(s.geom)] = 1;
    static_body[static_cast<std::size_t>(s.body)] = 1;
  }
  geom_spans_ = spansOf<Span>(static_geom);
  body_spans_ = spansOf<Span>(static_body);
  geom_pos_.assign(3 * static_cast<std::size_t>(m->ngeom), 0.0);
  geom_quat_.assign(4 * static_cast<std::size_t>(m->ngeom), 0.0);
  geom_margin_.assign(static_cast<std::size_t>(m->ngeom), 0.0);
  body_pos_.assign(3 * static_cast<std::size_t>(m->nbody), 0.0);
  body_quat_.assign(4 * static_cast<std::size_t>(m->nbody), 0.0);
  contype_.assign(m->geom_contype, m->geom_contype + m->ngeom);
  conaffinity_.assign(m->geom_conaffinity, m->geom_conaffinity + m->ngeom);
  enableflags_ = m->opt.enableflags;
  o_margin_ = m->opt.o_margin;
  q_ref_.assign(static_cast<std::size_t>(m->njnt), 0.0);
  weight_.assign(static_cast<std::size_t>(m->njnt), 0.0);
  lever_.assign(static_cast<std::size_t>(m->njnt) * moving_.size(), 0.0);
  active_ = true;
}

bool ContactGate::staticsUnchanged(const mjModel* m) const {
  // What the candidate pairs and their bounds were built from, besides the sizes (growth()).
  if (m->opt.enableflags != enableflags_ || m->opt.o_margin != o_margin_) return false;
  const auto n = static_cast<std::size_t>(m->ngeom) * sizeof(int);
  if (std::memcmp(m->geom_contype, contype_.data(), n) != 0 ||
      std::memcmp(m->geom_conaffinity, conaffinity_.data(), n) != 0) {
    return false;
  }
  return sameSpans(m->geom_pos, geom_pos_, 3, geom_spans_) &&
         sameSpans(m->geom_quat, geom_quat_, 4, geom_spans_) &&
         sameSpans(m->geom_margin, geom_margin_, 1, geom_spans_) &&
         sameSpans(m->body_pos, body_pos_, 3, body_spans_) &&
         sameSpans(m->body_quat, body_quat_, 4, body_spans_);
}

double ContactGate::growth(const mjModel* m) const {
  double grown = 0.0;
  for (const StaticGeom& s : statics_) {
    const double* size = m->geom_size + 3 * s.geom;
    for (int i = 0; i < 3; ++i) grown = std::max(grown, size[i] - s.size[i]);
    grown = std::max(grown, m->geom_rbound[s.geom] - s.rbound);
  }
  return grown;
}

double ContactGate::budgetUsed(const mjModel* m, const mjData* d) const {
  double used = 0.0;
  for (std::size_t j = 0; j < q_ref_.size(); ++j) {
    used += std::abs(d->qpos[qpos_adr_[j]] - q_ref_[j]) * weight_[j];
  }
  return used + growth(m) * inv_min_clearance_;
}

bool ContactGate::renew(const mjModel* m, mjData* d) {
  ++renewals_;
  have_reference_ = false;
  // The kinematics of this qpos: exactly what mj_step computes first from it.
  mj_kinematics(m, d);
  std::fill(weight_.begin(), weight_.end(), 0.0);
  inv_min_clearance_ = 0.0;
  const bool override_margin = (m->opt.enableflags & mjENBL_OVERRIDE) != 0;
  std::vector<double>& lever = lever_;
  std::fill(lever.begin(), lever.end(), 0.0);
  for (std::size_t a = 0; a < moving_.size(); ++a) {
    const double* c = d->geom_xpos + 3 * moving_[a].geom;
    for (int j : moving_[a].joints) {
      const double* anchor = d->xanchor + 3 * j;
      const double* axis = d->xaxis + 3 * j;
      const double r[3] = {c[0] - anchor[0], c[1] - anchor[1], c[2] - anchor[2]};
      lever[a * q_ref_.size() + static_cast<std::size_t>(j)] =
          norm3(r[1] * axis[2] - r[2] * axis[1], r[2] * axis[0] - r[0] * axis[2],
                r[0] * axis[1] - r[1] * axis[0]);
    }
  }
  for (const Pair& p : pairs_) {
    const int ga = moving_[static_cast<std::size_t>(p.a)].geom;
    const int gb = p.b_moving ? moving_[static_cast<std::size_t>(p.b)].geom
                              : statics_[static_cast<std::size_t>(p.b)].geom;
    const double margin =
        override_margin ? m->opt.o_margin : std::max(m->geom_margin[ga], m->geom_margin[gb]);
    const double* ca = d->geom_xpos + 3 * ga;
    double distance;
    if (p.b_moving) {
      const double* cb = d->geom_xpos + 3 * gb;
      distance = norm3(ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]) - m->geom_rbound[gb];
    } else {
      distance = distanceLowerBound(m, d, gb, ca);
    }
    const double clearance = distance - m->geom_rbound[ga] - margin - kCushion;
    if (!(clearance > 0.0)) return false;
    for (std::size_t j = 0; j < q_ref_.size(); ++j) {
      double r = lever[static_cast<std::size_t>(p.a) * q_ref_.size() + j];
      if (p.b_moving) r += lever[static_cast<std::size_t>(p.b) * q_ref_.size() + j];
      weight_[j] = std::max(weight_[j], r / clearance);
    }
    inv_min_clearance_ = std::max(inv_min_clearance_, 1.0 / clearance);
  }
  for (std::size_t j = 0; j < q_ref_.size(); ++j) q_ref_[j] = d->qpos[qpos_adr_[j]];
  for (StaticGeom& s : statics_) {
    const int g = s.geom;
    std::memcpy(s.size, m->geom_size + 3 * g, sizeof s.size);
    s.rbound = m->geom_rbound[g];
  }
  keepSpans(m->geom_pos, geom_pos_, 3, geom_spans_);
  keepSpans(m->geom_quat, geom_quat_, 4, geom_spans_);
  keepSpans(m->geom_margin, geom_margin_, 1, geom_spans_);
  keepSpans(m->body_pos, body_pos_, 3, body_spans_);
  keepSpans(m->body_quat, body_quat_, 4, body_spans_);
  have_reference_ = true;
  return true;
}

void ContactGate::beforeStep(mjModel* m, mjData* d) {
  if (!active_) return;
  ++steps_;
  bool skip = false;
  if (!mjcb_contactfilter) {
    if (have_reference_ && !staticsUnchanged(m)) have_reference_ = false;
    double used = have_reference_ ? budgetUsed(m, d) : 1.0;
    if (used >= kRenewAt && backoff_ == 0) {
      if (renew(m, d)) {
        used = budgetUsed(m, d);  // this qpos is the reference: only growth, i.e. 0
      } else {
        backoff_ = kBackoffSteps;
      }
    } else if (backoff_ > 0) {
      --backoff_;
    }
    skip = have_reference_ && used < 1.0;
  }
  // The model's own flags (mjModel is shared with the renderer and the gravity scratch data,
  // neither of which depends on contacts).
  if (skip) {
    m->opt.disableflags |= mjDSBL_CONTACT;
    ++skipped_;
  } else {
    m->opt.disableflags &= ~mjDSBL_CONTACT;
  }
}

}  // namespace remedi::sim
