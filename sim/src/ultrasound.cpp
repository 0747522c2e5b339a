#include "remedi/sim/ultrasound.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace remedi::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kSilentDb = -1000.0f;  // anechoic: no echo at all
constexpr int kSpeckleTable = 4096;
constexpr int kAir = -2;
constexpr int kBackground = -1;
// Margin of the culling bounds (a sphere round each shape, a capsule's axis line), far above
// rounding: a line that misses a bound by more cannot have a sample inside the shape.
constexpr double kBoundMargin = 1e-3;  // [m]

Matrix3d eulerXyz(const Vector3d& e) {
  return (Eigen::AngleAxisd(e.x(), Vector3d::UnitX()) *
          Eigen::AngleAxisd(e.y(), Vector3d::UnitY()) * Eigen::AngleAxisd(e.z(), Vector3d::UnitZ()))
      .toRotationMatrix();
}

std::uint64_t mix(std::uint64_t x) {  // splitmix64's finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Roots of A t^2 + B t + C = 0 as an interval; false when there is none.
bool quadratic(double a, double b, double c, double& t0, double& t1) {
  if (a < 1e-300) {
    if (c <= 0.0) {
      t0 = -kInf;
      t1 = kInf;
      return true;
    }
    return false;
  }
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  t0 = (-b - sq) / (2.0 * a);
  t1 = (-b + sq) / (2.0 * a);
  return true;
}

// 20 log10(x) for x > 0, to about 0.05 dB: log2 from the float's exponent and a quadratic of
// its mantissa (m in [1, 2)).
float fastDb(float x) {
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const auto e =
      static_cast<float>(static_cast<int>((bits >> 23) & 255u) - 128);  // P(m) ~ 1 + log2(m)
  bits = (bits & 0x007fffffu) | 0x3f800000u;
  float m;
  std::memcpy(&m, &bits, sizeof m);
  const float log2 = e + (-0.34484843f * m + 2.02466578f) * m - 0.67487759f;
  return 6.0205999f * log2;
}

bool sphere(const Vector3d& o, const Vector3d& d, const Vector3d& c, double r, double& t0,
            double& t1) {
  const Vector3d w = o - c;
  return quadratic(d.squaredNorm(), 2.0 * w.dot(d), w.squaredNorm() - r * r, t0, t1);
}

}  // namespace

UltrasoundImager::UltrasoundImager(const AnatomyParams& anatomy, const ImagingParams& imaging,
                                   const ProbeImagingParams& probe,
                                   std::vector<SkinEllipsoid> skins, std::uint64_t seed)
    : anatomy_(anatomy), imaging_(imaging), probe_(probe), skins_(std::move(skins)), seed_(seed) {
  if (anatomy_.tissues.empty()) throw std::invalid_argument("ultrasound: no tissues");
  lines_ = probe_.lines;
  samples_ = probe_.samples;
  dr_ = probe_.depth / samples_;
  half_sector_ = 0.5 * probe_.sector_deg * std::numbers::pi / 180.0;
  const double f_mhz = probe_.frequency * 1e-6;
  const double dr_cm = dr_ * 100.0;
  for (const AcousticTissue& t : anatomy_.tissues) {
    echo_db_.push_back(t.anechoic || t.echogenicity <= 0.0
                           ? kSilentDb
                           : static_cast<float>(20.0 * std::log10(t.echogenicity)));
    loss_per_sample_db_.push_back(static_cast<float>(2.0 * t.attenuation * f_mhz * dr_cm));
    // A cell holds at least one scatterer with probability 1 - exp(-density * volume).
    const double cell_mm = imaging_.speckle_cell * 1000.0;
    const double p = 1.0 - std::exp(-t.scatterer_density * cell_mm * cell_mm * cell_mm);
    occupancy_.push_back(static_cast<std::uint32_t>(std::min(p, 1.0) * 4294967295.0));
  }
  // Rayleigh amplitude by quantile, divided by its mean sqrt(pi/2).
  speckle_lin_.resize(kSpeckleTable);
  for (int k = 0; k < kSpeckleTable; ++k) {
    const double u = (k + 0.5) / kSpeckleTable;
    const double a = std::sqrt(-2.0 * std::log(1.0 - u)) / std::sqrt(std::numbers::pi / 2.0);
    speckle_lin_[static_cast<std::size_t>(k)] = static_cast<float>(a);
  }
  for (const OrganShape& o : anatomy_.organs) {
    Shape s{};
    s.kind = o.kind;
    s.R = eulerXyz(o.euler);
    s.c = o.center_T;
    s.size = o.size;
    s.shift = o.breathing_shift_T;
    s.tissue = o.tissue;
    if (o.kind == OrganShapeKind::kCapsule) {
      const Vector3d ab = o.to_T - o.center_T;
      s.length = ab.norm();
      s.axis = s.length > 0.0 ? Vector3d(ab / s.length) : Vector3d::UnitX();
    }
    const std::string& v = o.view.empty() ? o.name : o.view;
    auto it = std::find(view_names_.begin(), view_names_.end(), v);
    s.view = static_cast<int>(it - view_names_.begin());
    if (it == view_names_.end()) view_names_.push_back(v);
    shapes_.push_back(s);
  }
  view_fraction_.assign(view_names_.size(), 0.0);
  // Each line's direction in the scan plane (lineGeometry()), computed once: the same
  // expressions as there, so the same bits.
  {
    const double dtheta = 2.0 * half_sector_ / lines_;
    line_cos_.resize(static_cast<std::size_t>(lines_));
    line_sin_.resize(static_cast<std::size_t>(lines_));
    for (int i = 0; i < lines_; ++i) {
      const double theta = -half_sector_ + (i + 0.5) * dtheta;
      line_cos_[static_cast<std::size_t>(i)] = std::cos(theta);
      line_sin_[static_cast<std::size_t>(i)] = std::sin(theta);
    }
  }
  // A sphere round each shape (at exhalation; it moves with the shape), with a margin far
  // above rounding: a line that misses it by more cannot have a sample inside the shape.
  for (Shape& sh : shapes_) {
    switch (sh.kind) {
      case OrganShapeKind::kEllipsoid:
        sh.bound_c = sh.c;
        sh.bound_r = sh.size.maxCoeff();
        break;
      case OrganShapeKind::kBox:
        sh.bound_c = sh.c;
        sh.bound_r = sh.size.norm();
        break;
      case OrganShapeKind::kCapsule:
        sh.bound_c = sh.c + 0.5 * sh.length * sh.axis;
        sh.bound_r = 0.5 * sh.length + sh.size.x();
        break;
    }
    sh.bound_r += kBoundMargin;
  }
  near_.reserve(shapes_.size());
  bound_now_.assign(shapes_.size(), Vector3d::Zero());
  c_now_.assign(shapes_.size(), Vector3d::Zero());
  end_now_.assign(shapes_.size(), Vector3d::Zero());
  spans_.reserve(skins_.size() + shapes_.size());
  labels_.assign(static_cast<std::size_t>(samples_), kAir);
  amp_.assign(static_cast<std::size_t>(samples_), 0.0f);
  base_db_.assign(static_cast<std::size_t>(samples_), 0.0f);
  boundary_db_.assign(static_cast<std::size_t>(samples_), kSilentDb);
  lines_grey_.assign(static_cast<std::size_t>(lines_ * samples_), 0);
  line_coupled_.assign(static_cast<std::size_t>(lines_), 0);
  // Area of a sample of the fan: (R + r) dtheta dr (convex, R = 0 for a phased array).
  const double dtheta = 2.0 * half_sector_ / lines_;
  const double apex = probe_.kind == ProbeKind::kConvex ? probe_.radius : 0.0;
  sample_area_.resize(static_cast<std::size_t>(samples_));
  fan_area_ = 0.0;
  for (int j = 0; j < samples_; ++j) {
    sample_area_[static_cast<std::size_t>(j)] = (apex + (j + 0.5) * dr_) * dtheta * dr_;
    fan_area_ += sample_area_[static_cast<std::size_t>(j)] * lines_;
  }
  // Scan conversion: square pixels that hold the fan, centred across.
  width_ = imaging_.width;
  height_ = imaging_.height;
  u_max_ = (apex + probe_.depth) * std::sin(half_sector_);
  v_min_ = apex * std::cos(half_sector_) - apex;
  pixel_ = std::max(2.0 * u_max_ / width_, (probe_.depth - v_min_) / height_);
  map_.resize(static_cast<std::size_t>(width_ * height_));
  image_.assign(static_cast<std::size_t>(width_ * height_), 0);
  for (int row = 0; row < height_; ++row) {
    for (int col = 0; col < width_; ++col) {
      const Eigen::Vector2d uv = pixelToPlane(col, row);
      const double theta = std::atan2(uv.x(), uv.y() + apex);
      const double r = std::hypot(uv.x(), uv.y() + apex) - apex;
      // line i's centre is at theta_i = -half + (i + 0.5) dtheta; sample j's at (j + 0.5) dr
      const double fi = (theta + half_sector_) / dtheta - 0.5;
      const double fj = r / dr_ - 0.5;
      PixelMap& pm = map_[static_cast<std::size_t>(row * width_ + col)];
      if (fi < 0.0 || fi > lines_ - 1 || fj < 0.0 || fj > samples_ - 1 || r < 0.0) {
        pm.base = UINT32_MAX;
        continue;
      }
      const int i0 = std::min(static_cast<int>(fi), lines_ - 2);
      const int j0 = std::min(static_cast<int>(fj), samples_ - 2);
      pm.base = static_cast<std::uint32_t>(i0 * samples_ + j0);
      pm.wi = static_cast<std::uint16_t>(std::lround((fi - i0) * 256.0));
      pm.wj = static_cast<std::uint16_t>(std::lround((fj - j0) * 256.0));
    }
  }
}

Eigen::Vector2d UltrasoundImager::pixelToPlane(int col, int row) const {
  return {(col + 0.5 - 0.5 * width_) * pixel_, v_min_ + (row + 0.5) * pixel_};
}

bool UltrasoundImager::inFan(int col, int row) const {
  return map_[static_cast<std::size_t>(row * width_ + col)].base != UINT32_MAX;
}

Vector3d UltrasoundImager::planeToTorso(const ScanState& s, const Eigen::Vector2d& uv) const {
  return s.p_TP + s.R_TP.col(0) * uv.y() + s.R_TP.col(1) * uv.x();
}

void UltrasoundImager::lineGeometry(const ScanState& s, int i, Vector3d& origin, Vector3d& dir,
                                    Vector3d& element) const {
  const Vector3d x = s.R_TP.col(0), y = s.R_TP.col(1);
  dir = line_cos_[static_cast<std::size_t>(i)] * x + line_sin_[static_cast<std::size_t>(i)] * y;
  if (probe_.kind == ProbeKind::kConvex) {
    // The face is an arc of radius R about a virtual apex R behind P; lines are its normals.
    const Vector3d apex = s.p_TP - probe_.radius * x;
    origin = apex + probe_.radius * dir;
    element = origin;
  } else {
    // Every line starts at P; the part of the array that steers it is the side it leans to.
    origin = s.p_TP;
    element = s.p_TP + y * (probe_.aperture * ((i + 0.5) / lines_ - 0.5));
  }
}

bool UltrasoundImager::coupledAt(const Vector3d& p, double rise) const {
  // Whether p is deeper than coupling_indentation under the union of the skin ellipsoids:
  // the union's depth is the largest skin's, first order in the implicit function as
  // TissueContact::signedDistance() computes it, and a skin whose centre is at p counts its
  // smallest semi-axis. That maximum only grows, so the first skin deeper than the limit
  // decides, unless a later skin's centre could be at p (its depth would then be that
  // semi-axis, not the running maximum): |p - c| beyond 4e-12 semi-axes in some coordinate
  // rules that out (g > 1e-12 however it rounds).
  const double limit = probe_.coupling_indentation;
  double best = -kInf;
  for (std::size_t k = 0; k < skins_.size(); ++k) {
    const SkinEllipsoid& sk = skins_[k];
    Vector3d s = sk.semi_axes;
    s.z() += rise;
    const Vector3d scaled = (p - sk.center_T).cwiseQuotient(s);
    const double g = scaled.norm();
    if (g < 1e-12) return s.minCoeff() > limit;
    const Vector3d grad = scaled.cwiseQuotient(s) / g;
    best = std::max(best, -(g - 1.0) / grad.norm());
    if (best > limit) {
      bool centre_later = false;
      for (std::size_t q = k + 1; q < skins_.size(); ++q) {
        Vector3d sq = skins_[q].semi_axes;
        sq.z() += rise;
        centre_later =
            centre_later || (p - skins_[q].center_T).cwiseAbs().maxCoeff() <= 4e-12 * sq.maxCoeff();
      }
      if (!centre_later) return true;
    }
  }
  return best > limit;
}

bool UltrasoundImager::intersect(const Shape& sh, const Vector3d& c, const Vector3d& end,
                                 const Vector3d& o, const Vector3d& d, double& t0,
                                 double& t1) const {
  switch (sh.kind) {
    case OrganShapeKind::kEllipsoid: {
      const Vector3d ol = (sh.R.transpose() * (o - c)).cwiseQuotient(sh.size);
      const Vector3d dl = (sh.R.transpose() * d).cwiseQuotient(sh.size);
      return quadratic(dl.squaredNorm(), 2.0 * ol.dot(dl), ol.squaredNorm() - 1.0, t0, t1);
    }
    case OrganShapeKind::kBox: {
      const Vector3d ol = sh.R.transpose() * (o - c);
      const Vector3d dl = sh.R.transpose() * d;
      t0 = -kInf;
      t1 = kInf;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(dl[k]) < 1e-15) {
          if (std::abs(ol[k]) > sh.size[k]) return false;
          continue;
        }
        double a = (-sh.size[k] - ol[k]) / dl[k], b = (sh.size[k] - ol[k]) / dl[k];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
      }
      return t0 <= t1;
    }
    case OrganShapeKind::kCapsule: {
      // Convex: the union of the finite cylinder and the two end spheres is one interval.
      const double r = sh.size.x();
      const Vector3d& ax = sh.axis;
      bool any = false;
      t0 = kInf;
      t1 = -kInf;
      auto take = [&](double a, double b) {
        if (a > b) return;
        any = true;
        t0 = std::min(t0, a);
        t1 = std::max(t1, b);
      };
      double a, b;
      if (sphere(o, d, c, r, a, b)) take(a, b);
      if (sphere(o, d, end, r, a, b)) take(a, b);
      const Vector3d w = o - c;
      const Vector3d dp = d - d.dot(ax) * ax, wp = w - w.dot(ax) * ax;
      if (quadratic(dp.squaredNorm(), 2.0 * wp.dot(dp), wp.squaredNorm() - r * r, a, b)) {
        const double hd = d.dot(ax), hw = w.dot(ax);
        if (std::abs(hd) < 1e-15) {
          if (hw >= 0.0 && hw <= sh.length) take(a, b);
        } else {
          double s0 = (0.0 - hw) / hd, s1 = (sh.length - hw) / hd;
          if (s0 > s1) std::swap(s0, s1);
          take(std::max(a, s0), std::min(b, s1));
        }
      }
      return any;
    }
  }
  return false;
}

void UltrasoundImager::form(const ScanState& s) {
  scan(s, true);
  // Scan conversion.
  const std::uint8_t* g = lines_grey_.data();
  const auto m = static_cast<std::uint32_t>(samples_);
  for (std::size_t k = 0; k < map_.size(); ++k) {
    const PixelMap& pm = map_[k];
    if (pm.base == UINT32_MAX) {
      image_[k] = 0;
      continue;
    }
    const std::uint8_t* p = g + pm.base;
    const std::uint32_t wi = pm.wi, wj = pm.wj;
    const std::uint32_t top = p[0] * (256 - wj) + p[1] * wj;
    const std::uint32_t bottom = p[m] * (256 - wj) + p[m + 1] * wj;
    image_[k] = static_cast<std::uint8_t>((top * (256 - wi) + bottom * wi + 32768) >> 16);
  }
}

void UltrasoundImager::measure(const ScanState& s) {
  scan(s, false);
}

void UltrasoundImager::measureLine() {
  // The view fractions only, from the line's spans: the same sums in the same order as the
  // image's pass in scan() (the same bits), without its echo arithmetic and without a label
  // per sample. From sample a, the label is the last span that covers a; it holds up to that
  // span's end or the first later span's start, whichever comes first: a piece, whose cells
  // are summed in a register. Nothing is added after a shadow: of a reflector, its
  // first sample only; nothing beyond air.
  const int n_spans = static_cast<int>(spans_.size());
  int a = 0;
  while (a < samples_) {
    int k = n_spans - 1;
    while (k >= 0 && (spans_[static_cast<std::size_t>(k)].j0 > a ||
                      spans_[static_cast<std::size_t>(k)].j1 < a)) {
      --k;
    }
    if (k < 0) break;  // air
    const Span& sp = spans_[static_cast<std::size_t>(k)];
    int b = sp.j1 + 1;
    for (int q = k + 1; q < n_spans; ++q) {
      const int j0 = spans_[static_cast<std::size_t>(q)].j0;
      if (j0 > a && j0 < b) b = j0;
    }
    const int label = sp.label;
    const int tissue =
        label < 0 ? anatomy_.background : shapes_[static_cast<std::size_t>(label)].tissue;
    const bool reflector = anatomy_.tissues[static_cast<std::size_t>(tissue)].reflector;
    if (label >= 0) {
      double& fraction =
          view_fraction_[static_cast<std::size_t>(shapes_[static_cast<std::size_t>(label)].view)];
      double sum = fraction;
      const int end = reflector ? a + 1 : b;
      for (int j = a; j < end; ++j) sum += sample_area_[static_cast<std::size_t>(j)];
      fraction = sum;
    }
    if (reflector) break;
    a = b;
  }
}

void UltrasoundImager::scan(const ScanState& s, bool with_image) {
  std::fill(view_fraction_.begin(), view_fraction_.end(), 0.0);
  const double f_mhz = probe_.frequency * 1e-6;
  const auto tgc_per_sample =
      static_cast<float>(2.0 * imaging_.tgc_attenuation * f_mhz * dr_ * 100.0);
  const auto dr = static_cast<float>(imaging_.dynamic_range_db);
  const auto gain = static_cast<float>(imaging_.gain_db);
  const float grey_per_db = 255.0f / dr;
  const double inv_cell = 1.0 / imaging_.speckle_cell;
  const std::size_t n = static_cast<std::size_t>(samples_);
  // The shapes whose bounding sphere (moved by breathing) meets the fan's: the disc of the
  // scan plane the lines sweep, about the convex probe's virtual apex or the phased array's
  // face centre. The others cannot paint a sample of any line.
  const Vector3d z_plane = s.R_TP.col(2);
  const double apex_r = probe_.kind == ProbeKind::kConvex ? probe_.radius : 0.0;
  const Vector3d fan_c = s.p_TP - apex_r * s.R_TP.col(0);
  const double fan_r = apex_r + probe_.depth;
  near_.clear();
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    const Shape& sh = shapes_[k];
    const Vector3d bound_c = sh.bound_c + s.breathing * sh.shift;
    const Vector3d w = bound_c - fan_c;
    if (std::abs(w.dot(z_plane)) <= sh.bound_r && w.norm() <= fan_r + sh.bound_r) {
      near_.push_back(static_cast<int>(k));
      bound_now_[k] = bound_c;
      c_now_[k] = sh.c + s.breathing * sh.shift;
      end_now_[k] = c_now_[k] + sh.axis * sh.length;
    }
  }
  int coupled = 0;
  for (int i = 0; i < lines_; ++i) {
    std::uint8_t* grey = lines_grey_.data() + static_cast<std::size_t>(i) * n;
    Vector3d o, d, e;
    lineGeometry(s, i, o, d, e);
    const bool on = coupledAt(e, s.skin_rise);
    line_coupled_[static_cast<std::size_t>(i)] = on ? 1 : 0;
    if (!on) {
      if (with_image) std::memset(grey, 0, n);
      continue;
    }
    ++coupled;
    // Labels: air, then the skin's inside, then the shapes in order; each as the span of
    // samples it paints, a later span over an earlier one.
    spans_.clear();
    auto paint = [&](double t0, double t1, int label) {
      // samples whose centre (j + 0.5) dr lies in [t0, t1]
      const double a = std::ceil(t0 / dr_ - 0.5), b = std::floor(t1 / dr_ - 0.5);
      const int j0 = static_cast<int>(std::max(a, 0.0));
      const int j1 = static_cast<int>(std::min(b, static_cast<double>(samples_ - 1)));
      if (j0 <= j1) spans_.push_back({j0, j1, label});
    };
    for (const SkinEllipsoid& sk : skins_) {
      Vector3d sa = sk.semi_axes;
      sa.z() += s.skin_rise;
      const Vector3d ol = (o - sk.center_T).cwiseQuotient(sa), dl = d.cwiseQuotient(sa);
      double t0, t1;
      if (quadratic(dl.squaredNorm(), 2.0 * ol.dot(dl), ol.squaredNorm() - 1.0, t0, t1)) {
        paint(t0, t1, kBackground);
      }
    }
    for (const int k : near_) {
      const auto ks = static_cast<std::size_t>(k);
      const Shape& sh = shapes_[ks];
      // The line's samples lie on the segment o .. o + depth d (d is a unit vector): skip the
      // shape when the segment misses its bounding sphere.
      const Vector3d w = bound_now_[ks] - o;
      const double along = std::clamp(w.dot(d), 0.0, probe_.depth);
      if ((w - along * d).squaredNorm() > sh.bound_r * sh.bound_r) continue;
      if (sh.kind == OrganShapeKind::kCapsule) {
        // A long capsule (the aorta, the spine) meets most lines' segments' bounding sphere
        // but few lines: skip the line when it passes farther than the radius (plus the
        // margin) from the axis' line, |w.n| / |n| with n = d x axis (0 > 0 if parallel).
        const Vector3d n_line = d.cross(sh.axis);
        const double wn = (c_now_[ks] - o).dot(n_line);
        const double rr = sh.size.x() + kBoundMargin;
        if (wn * wn > rr * rr * n_line.squaredNorm()) continue;
      }
      double t0, t1;
      if (intersect(sh, c_now_[ks], end_now_[ks], o, d, t0, t1) && t1 >= 0.0) {
        paint(t0, t1, k);
      }
    }
    if (!with_image) {
      measureLine();
      continue;
    }
    std::fill(labels_.begin(), labels_.end(), kAir);
    for (const Span& sp : spans_) {
      std::fill(labels_.begin() + sp.j0, labels_.begin() + sp.j1 + 1, sp.label);
    }
    // Along the line.
    float att = 0.0f, tgc = 0.0f;
    int prev_tissue = -1;
    bool shadowed = false;
    std::size_t j = 0;
    for (; j < n; ++j) {
      const int label = labels_[j];
      if (label == kAir) break;  // air reflects everything: nothing beyond
      const int tissue =
          label < 0 ? anatomy_.background : shapes_[static_cast<std::size_t>(label)].tissue;
      const AcousticTissue& t = anatomy_.tissues[static_cast<std::size_t>(tissue)];
      float boundary_db = kSilentDb;
      if (prev_tissue >= 0 && tissue != prev_tissue) {
        const double z1 = anatomy_.tissues[static_cast<std::size_t>(prev_tissue)].impedance;
        const double z2 = t.impedance;
        const double refl = std::abs(z2 - z1) / (z2 + z1);
        if (refl > 0.0) {
          boundary_db = static_cast<float>(20.0 * std::log10(imaging_.specular_gain * refl));
          att += static_cast<float>(-2.0 * 10.0 * std::log10(std::max(1.0 - refl * refl, 1e-12)));
        }
      }
      prev_tissue = tissue;
      const float loss = loss_per_sample_db_[static_cast<std::size_t>(tissue)];
      const float att_mid = att + 0.5f * loss;
      const float tgc_mid = tgc + 0.5f * tgc_per_sample;
      att += loss;
      tgc += tgc_per_sample;
      if (!shadowed && label >= 0) {
        view_fraction_[static_cast<std::size_t>(shapes_[static_cast<std::size_t>(label)].view)] +=
            sample_area_[j];
      }
      if (t.reflector) shadowed = true;
      if (!with_image) continue;
      float amp = 0.0f;
      const float echo = echo_db_[static_cast<std::size_t>(tissue)];
      if (echo > kSilentDb) {
        // The sample's point in the tissue's own frame: the shape's (shifted by breathing) or T.
        Vector3d p = o + d * ((static_cast<double>(j) + 0.5) * dr_);
        if (label >= 0) p -= s.breathing * shapes_[static_cast<std::size_t>(label)].shift;
        const auto ix = static_cast<std::int64_t>(std::floor(p.x() * inv_cell));
        const auto iy = static_cast<std::int64_t>(std::floor(p.y() * inv_cell));
        const auto iz = static_cast<std::int64_t>(std::floor(p.z() * inv_cell));
        const std::uint64_t h =
            mix(seed_ ^ mix(static_cast<std::uint64_t>(ix) ^
                            mix(static_cast<std::uint64_t>(iy) ^
                                mix(static_cast<std::uint64_t>(iz) ^
                                    (static_cast<std::uint64_t>(label + 2) << 48)))));
        if (static_cast<std::uint32_t>(h >> 32) <= occupancy_[static_cast<std::size_t>(tissue)]) {
          amp = static_cast<float>(t.echogenicity) * speckle_lin_[h & (kSpeckleTable - 1)];
        }
      }
      amp_[j] = amp;
      base_db_[j] = -att_mid + tgc_mid + gain;
      boundary_db_[j] = boundary_db;
    }
    if (!with_image) continue;
    // The pulse's length: each sample's amplitude averaged with its neighbours' in the same
    // shape (1/4, 1/2, 1/4; edges stay sharp), then log-compressed.
    const std::size_t end = j;
    for (std::size_t k = 0; k < end; ++k) {
      const int label = labels_[k];
      float sum = 2.0f * amp_[k], weight = 2.0f;
      if (k > 0 && labels_[k - 1] == label) sum += amp_[k - 1], weight += 1.0f;
      if (k + 1 < end && labels_[k + 1] == label) sum += amp_[k + 1], weight += 1.0f;
      float level = sum > 0.0f ? fastDb(sum / weight) : kSilentDb;
      level = std::max(level, boundary_db_[k]);
      const float gv = (level + base_db_[k] + dr) * grey_per_db;
      grey[k] = static_cast<std::uint8_t>(gv <= 0.0f ? 0.0f : gv >= 255.0f ? 255.0f : gv + 0.5f);
    }
    if (end < n) std::memset(grey + end, 0, n - end);
  }
  coupled_ = static_cast<double>(coupled) / lines_;
  for (double& v : view_fraction_) v /= fan_area_;
}

}  // namespace remedi::sim
