// The ultrasound image (sim/ultrasound.hpp) against closed-form oracles: the scan plane's
// section of an analytic shape, the attenuation law, the beam geometry behind a rib, the
// skin's exact distance for coupling. Synthetic anatomies, not models/patient.yaml.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "remedi/sim/ultrasound.hpp"
#include "support/alloc_counter.hpp"

using namespace remedi;
using namespace remedi::sim;

namespace {

constexpr double kSkinRadius = 0.2;  // a spherical skin about T's origin: exact distances

AcousticTissue soft() {
  return {"soft", 1.0, 20.0, 0.5, 1.63, false, false};
}

AnatomyParams homogeneous() {
  AnatomyParams a;
  a.tissues = {soft()};
  a.background = 0;
  return a;
}

std::vector<SkinEllipsoid> sphereSkin() {
  return {SkinEllipsoid{Vector3d::Zero(), Vector3d::Constant(kSkinRadius)}};
}

// Probe on top of the sphere, beams down (x_P = -z), array along +x (y_P = x).
ScanState onTop(double indentation, double tilt_rad = 0.0) {
  ScanState s;
  Matrix3d R;
  R.col(0) = Vector3d(0, 0, -1);
  R.col(1) = Vector3d(1, 0, 0);
  R.col(2) = R.col(0).cross(R.col(1));
  // Tilt within the scan plane: about z_P.
  s.R_TP = R * Eigen::AngleAxisd(tilt_rad, Vector3d::UnitZ()).toRotationMatrix();
  s.p_TP = Vector3d(0, 0, kSkinRadius - indentation);
  return s;
}

ProbeImagingParams convex() {
  return ProbeImagingParams{};  // 3.5 MHz, 65 deg, 16 cm, R 50 mm
}

// Depth along the beam of pixel (u, v) for the convex probe: its distance from the virtual
// apex R behind P, minus R (the probe's geometry, docs/ultrasound.md).
double beamDepth(const ProbeImagingParams& p, const Eigen::Vector2d& uv) {
  return std::hypot(uv.x(), uv.y() + p.radius) - p.radius;
}

}  // namespace

TEST_CASE("a large organ's region in the image is the scan plane's section of its shape") {
  AnatomyParams a = homogeneous();
  a.tissues.push_back({"cyst", 0.0, 0.0, 0.002, 1.50, false, true});
  OrganShape cyst;
  cyst.name = "cyst";
  cyst.tissue = 1;
  cyst.kind = OrganShapeKind::kEllipsoid;
  cyst.center_T = Vector3d(0.012, 0.004, kSkinRadius - 0.085);
  cyst.size = Vector3d(0.04, 0.02, 0.025);
  cyst.euler = Vector3d(0.0, 0.3, 0.2);
  a.organs = {cyst};
  ImagingParams im;
  UltrasoundImager us(a, im, convex(), sphereSkin(), 7);
  const ScanState s = onTop(0.015);
  us.form(s);
  REQUIRE(us.coupled() == 1.0);
  // Oracle: the pixel's point in T inside the ellipsoid (x' R^T (p - c) / s, |.| < 1).
  const Matrix3d R = (Eigen::AngleAxisd(cyst.euler.x(), Vector3d::UnitX()) *
                      Eigen::AngleAxisd(cyst.euler.y(), Vector3d::UnitY()) *
                      Eigen::AngleAxisd(cyst.euler.z(), Vector3d::UnitZ()))
                         .toRotationMatrix();
  long both = 0, either = 0;
  Eigen::Vector2d c_truth = Eigen::Vector2d::Zero(), c_image = Eigen::Vector2d::Zero();
  long n_truth = 0, n_image = 0;
  for (int row = 0; row < us.height(); ++row) {
    for (int col = 0; col < us.width(); ++col) {
      if (!us.inFan(col, row)) continue;
      const Eigen::Vector2d uv = us.pixelToPlane(col, row);
      const Vector3d p = us.planeToTorso(s, uv);
      const bool truth =
          (R.transpose() * (p - cyst.center_T)).cwiseQuotient(cyst.size).norm() < 1.0;
      const bool image = us.image()[static_cast<std::size_t>(row * us.width() + col)] < 40;
      both += truth && image;
      either += truth || image;
      if (truth) c_truth += uv, ++n_truth;
      if (image) c_image += uv, ++n_image;
    }
  }
  REQUIRE(n_truth > 2000);  // a large organ: thousands of pixels
  const double iou = static_cast<double>(both) / static_cast<double>(either);
  c_truth /= static_cast<double>(n_truth);
  c_image /= static_cast<double>(n_image);
  INFO("IoU " << iou << ", centroid offset " << (c_image - c_truth).norm() * 1000 << " mm");
  CHECK(iou >= 0.8);
  CHECK((c_image - c_truth).norm() < 0.002);
}

TEST_CASE("homogeneous tissue: flat after TGC, falling by the attenuation law without it") {
  const AnatomyParams a = homogeneous();
  const ProbeImagingParams p = convex();
  const ScanState s = onTop(0.015);
  auto bandMeans = [&](const ImagingParams& im, double from_cm, double to_cm) {
    UltrasoundImager us(a, im, p, sphereSkin(), 3);
    us.form(s);
    std::vector<double> sum(static_cast<std::size_t>(to_cm - from_cm), 0.0), n(sum.size(), 0.0);
    for (int row = 0; row < us.height(); ++row) {
      for (int col = 0; col < us.width(); ++col) {
        if (!us.inFan(col, row)) continue;
        const double r_cm = beamDepth(p, us.pixelToPlane(col, row)) * 100.0;
        if (r_cm < from_cm || r_cm >= to_cm) continue;
        const auto k = static_cast<std::size_t>(r_cm - from_cm);
        sum[k] += us.image()[static_cast<std::size_t>(row * us.width() + col)];
        n[k] += 1.0;
      }
    }
    for (std::size_t k = 0; k < sum.size(); ++k) sum[k] /= n[k];
    return sum;
  };
  SECTION("TGC that undoes the tissue's attenuation: every 1 cm band within 1.5 dB") {
    ImagingParams im;
    im.tgc_attenuation = 0.5;
    const std::vector<double> m = bandMeans(im, 1.0, 15.0);
    const double band_grey = 1.5 * 255.0 / im.dynamic_range_db;
    const auto [lo, hi] = std::minmax_element(m.begin(), m.end());
    INFO("band means from " << *lo << " to " << *hi << " grey, allowed spread " << 2 * band_grey);
    CHECK(*hi - *lo < 2.0 * band_grey);
  }
  SECTION("no TGC: the log-compressed mean falls by 2 alpha f per cm") {
    ImagingParams im;
    im.tgc_attenuation = 0.0;
    const std::vector<double> m = bandMeans(im, 1.0, 7.0);
    // Least-squares slope of band mean against band centre depth.
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double nb = static_cast<double>(m.size());
    for (std::size_t k = 0; k < m.size(); ++k) {
      const double x = 1.5 + static_cast<double>(k);
      sx += x, sy += m[k], sxx += x * x, sxy += x * m[k];
    }
    const double slope = (nb * sxy - sx * sy) / (nb * sxx - sx * sx);
    const double law = -2.0 * 0.5 * (p.frequency * 1e-6) * 255.0 / im.dynamic_range_db;
    INFO("slope " << slope << " grey/cm, law " << law);
    CHECK(slope == Approx(law).epsilon(0.05));
  }
}

TEST_CASE("below a rib the image is dark, beside it at the same depth it is not") {
  AnatomyParams a = homogeneous();
  a.tissues.push_back({"bone", 1.5, 20.0, 20.0, 7.8, true, false});
  OrganShape rib;
  rib.name = "rib";
  rib.tissue = 1;
  rib.kind = OrganShapeKind::kCapsule;
  const double x_rib = 0.025, z_rib = kSkinRadius - 0.03, r_rib = 0.006;
  rib.center_T = Vector3d(x_rib, -0.05, z_rib);  // across the scan plane (the plane is y = 0)
  rib.to_T = Vector3d(x_rib, 0.05, z_rib);
  rib.size = Vector3d(r_rib, 0, 0);
  a.organs = {rib};
  const ProbeImagingParams p = convex();
  UltrasoundImager us(a, ImagingParams{}, p, sphereSkin(), 5);
  const ScanState s = onTop(0.015);
  us.form(s);
  // Oracle: in the plane (u = x, v = depth below P), the rib is a circle; a pixel is behind it
  // when the beam from the virtual apex through it passes the circle's centre closer than
  // r/2, and deeper than the circle. "Beside" is the mirror image (u -> -u).
  const Eigen::Vector2d centre(x_rib, (kSkinRadius - 0.015) - z_rib);
  const Eigen::Vector2d apex(0.0, -p.radius);
  double shadow = 0, beside = 0;
  long n_shadow = 0, n_beside = 0;
  for (int row = 0; row < us.height(); ++row) {
    for (int col = 0; col < us.width(); ++col) {
      if (!us.inFan(col, row)) continue;
      const Eigen::Vector2d uv = us.pixelToPlane(col, row);
      for (int side = 0; side < 2; ++side) {
        const Eigen::Vector2d q(side == 0 ? uv.x() : -uv.x(), uv.y());
        const Eigen::Vector2d dir = (q - apex).normalized();
        const Eigen::Vector2d w = centre - apex;
        const double along = w.dot(dir);
        const double off = (w - along * dir).norm();
        if (off < 0.5 * r_rib && (q - apex).norm() > along + 2.0 * r_rib &&
            (q - apex).norm() < along + 0.08) {
          const double g = us.image()[static_cast<std::size_t>(row * us.width() + col)];
          if (side == 0)
            shadow += g, ++n_shadow;
          else
            beside += g, ++n_beside;
        }
      }
    }
  }
  REQUIRE(n_shadow > 100);
  REQUIRE(n_beside > 100);
  const double ratio =
      (shadow / static_cast<double>(n_shadow)) / (beside / static_cast<double>(n_beside));
  INFO("shadow mean / beside mean = " << ratio);
  CHECK(ratio < 0.2);
}

TEST_CASE("coupling: lifted, no line and a black image - tilted, the lines whose face is in") {
  const AnatomyParams a = homogeneous();
  const ProbeImagingParams p = convex();
  UltrasoundImager us(a, ImagingParams{}, p, sphereSkin(), 1);
  SECTION("lifted 5 mm above the skin") {
    us.form(onTop(-0.005));
    CHECK(us.coupled() == 0.0);
    int lit = 0;
    for (int row = 0; row < us.height(); ++row) {
      for (int col = 0; col < us.width(); ++col) {
        if (us.rowDepth(row) > 0.001 &&
            us.image()[static_cast<std::size_t>(row * us.width() + col)] > 0)
          ++lit;
      }
    }
    CHECK(lit == 0);
  }
  SECTION("tilted 15 deg in the scan plane, 3 mm in at the centre") {
    const ScanState s = onTop(0.003, 15.0 * std::numbers::pi / 180.0);
    us.form(s);
    // Oracle: face element i on the arc of radius R about the apex R behind P; coupled when
    // the sphere's exact depth there, R_skin - |e|, is above the threshold.
    const double half = 0.5 * p.sector_deg * std::numbers::pi / 180.0;
    const Vector3d apex = s.p_TP - p.radius * s.R_TP.col(0);
    int expected = 0, agree = 0;
    for (int i = 0; i < p.lines; ++i) {
      const double th = -half + (i + 0.5) * 2.0 * half / p.lines;
      const Vector3d e =
          apex + p.radius * (std::cos(th) * s.R_TP.col(0) + std::sin(th) * s.R_TP.col(1));
      const bool in = kSkinRadius - e.norm() > p.coupling_indentation;
      expected += in;
      agree += in == us.lineCoupled(i);
    }
    INFO("expected " << expected << " of " << p.lines << " lines coupled");
    CHECK(expected > 0);
    CHECK(expected < p.lines);
    CHECK(agree == p.lines);
    CHECK(us.coupled() == Approx(static_cast<double>(expected) / p.lines));
  }
}

TEST_CASE("coupling under two overlapping skins: the union's depth, line by line") {
  // Two spherical skins (for a sphere the first-order depth the imager computes is exact:
  // R - |e - c|), overlapping; the probe across where the second one takes over. The
  // imager's test stops at the first skin deep enough; the oracle takes the union's depth in
  // full for every line's face element.
  const std::vector<SkinEllipsoid> skins = {
      SkinEllipsoid{Vector3d::Zero(), Vector3d::Constant(0.2)},
      SkinEllipsoid{Vector3d(0.12, 0.0, 0.0), Vector3d::Constant(0.15)}};
  const ProbeImagingParams p = convex();
  UltrasoundImager us(homogeneous(), ImagingParams{}, p, skins, 1);
  ScanState s;
  Matrix3d R;
  R.col(0) = Vector3d(0, 0, -1);
  R.col(1) = Vector3d(1, 0, 0);
  R.col(2) = R.col(0).cross(R.col(1));
  s.R_TP = R;
  // 3 mm under where the two skins' tops cross (x = 0.133 m, z = 0.149 m): the face's -x end
  // is under the first skin only, a stretch beyond the centre under the second only, the +x
  // end under neither.
  s.p_TP = Vector3d(0.133, 0.0, 0.146);
  us.form(s);
  const double half = 0.5 * p.sector_deg * std::numbers::pi / 180.0;
  const Vector3d apex = s.p_TP - p.radius * s.R_TP.col(0);
  int first_only = 0, second_only = 0, neither = 0, agree = 0;
  for (int i = 0; i < p.lines; ++i) {
    const double th = -half + (i + 0.5) * 2.0 * half / p.lines;
    const Vector3d e =
        apex + p.radius * (std::cos(th) * s.R_TP.col(0) + std::sin(th) * s.R_TP.col(1));
    const double d0 = 0.2 - e.norm();
    const double d1 = 0.15 - (e - skins[1].center_T).norm();
    const bool in0 = d0 > p.coupling_indentation, in1 = d1 > p.coupling_indentation;
    first_only += in0 && !in1;
    second_only += in1 && !in0;
    neither += !in0 && !in1;
    agree += (in0 || in1) == us.lineCoupled(i);
  }
  INFO("lines coupled by the first skin only " << first_only << ", by the second only "
                                               << second_only << ", by neither " << neither);
  // The pose exercises every case: the union is more than either skin.
  CHECK(first_only > 0);
  CHECK(second_only > 0);
  CHECK(neither > 0);
  CHECK(agree == p.lines);
}

TEST_CASE("the same seed gives the same image bytes, another seed other speckle") {
  const AnatomyParams a = homogeneous();
  UltrasoundImager one(a, ImagingParams{}, convex(), sphereSkin(), 11);
  UltrasoundImager two(a, ImagingParams{}, convex(), sphereSkin(), 11);
  UltrasoundImager other(a, ImagingParams{}, convex(), sphereSkin(), 12);
  const ScanState s = onTop(0.015);
  one.form(s);
  two.form(s);
  other.form(s);
  const std::vector<std::uint8_t> a1(one.image().begin(), one.image().end());
  const std::vector<std::uint8_t> a2(two.image().begin(), two.image().end());
  const std::vector<std::uint8_t> a3(other.image().begin(), other.image().end());
  CHECK(a1 == a2);
  CHECK(a1 != a3);
}

TEST_CASE("speckle is fixed in the tissue: a shape and probe shifted together image the same") {
  AnatomyParams a = homogeneous();
  a.tissues.push_back({"organ", 0.7, 20.0, 0.5, 1.63, false, false});
  OrganShape big;
  big.name = "organ";
  big.tissue = 1;
  big.kind = OrganShapeKind::kBox;
  big.center_T = Vector3d(0, 0, 0.05);
  big.size = Vector3d(0.15, 0.15, 0.16);               // fills the fan below the face
  big.breathing_shift_T = Vector3d(0.0, 0.0016, 0.0);  // along the skin: the skin stays
  a.organs = {big};
  UltrasoundImager us(a, ImagingParams{}, convex(), sphereSkin(), 4);
  ScanState s0 = onTop(0.015);
  s0.p_TP.y() = 0.0003;  // off the speckle cells' boundaries
  us.form(s0);
  const std::vector<std::uint8_t> exhaled(us.image().begin(), us.image().end());
  ScanState s1 = s0;
  s1.breathing = 0.5;                     // the organ moved 0.8 mm along y (across the plane)
  s1.p_TP += Vector3d(0.0, 0.0008, 0.0);  // and the probe with it
  us.form(s1);
  const std::vector<std::uint8_t> moved(us.image().begin(), us.image().end());
  ScanState s2 = s0;
  s2.breathing = 0.5;  // the organ moved, the probe did not
  us.form(s2);
  const std::vector<std::uint8_t> slipped(us.image().begin(), us.image().end());
  CHECK(moved == exhaled);
  CHECK(slipped != exhaled);
}

TEST_CASE("forming and measuring allocate nothing (the log's pass runs in the 1 kHz loop)") {
  AnatomyParams a = homogeneous();
  a.tissues.push_back({"bone", 1.5, 20.0, 20.0, 7.8, true, false});
  OrganShape rib;
  rib.name = "rib";
  rib.tissue = 1;
  rib.kind = OrganShapeKind::kCapsule;
  rib.center_T = Vector3d(0.02, -0.05, 0.17);
  rib.to_T = Vector3d(0.02, 0.05, 0.17);
  rib.size = Vector3d(0.006, 0, 0);
  a.organs = {rib};
  UltrasoundImager us(a, ImagingParams{}, convex(), sphereSkin(), 2);
  const ScanState s = onTop(0.015);
  us.form(s);  // warm
  remedi::test::AllocationCounter count;
  us.measure(s);
  us.form(s);
  CHECK(count.count() == 0);
}

namespace {
// Whether p lies in the organ (the shape's own definition, breathing applied).
bool insideOrgan(const OrganShape& o, const Vector3d& p, double breathing) {
  const Vector3d c = o.center_T + breathing * o.breathing_shift_T;
  const Matrix3d R = (Eigen::AngleAxisd(o.euler.x(), Vector3d::UnitX()) *
                      Eigen::AngleAxisd(o.euler.y(), Vector3d::UnitY()) *
                      Eigen::AngleAxisd(o.euler.z(), Vector3d::UnitZ()))
                         .toRotationMatrix();
  const Vector3d l = R.transpose() * (p - c);
  switch (o.kind) {
    case OrganShapeKind::kEllipsoid:
      return l.cwiseQuotient(o.size).squaredNorm() <= 1.0;
    case OrganShapeKind::kBox:
      return (l.cwiseAbs() - o.size).maxCoeff() <= 0.0;
    case OrganShapeKind::kCapsule: {
      const Vector3d b = o.to_T + breathing * o.breathing_shift_T;
      const double s = std::clamp((p - c).dot(b - c) / (b - c).squaredNorm(), 0.0, 1.0);
      return (p - (c + s * (b - c))).norm() <= o.size.x();
    }
  }
  return false;
}
}  // namespace

TEST_CASE(
    "view fractions: the area of the sample cells whose centre is in each organ, also "
    "for organs that graze the fan's plane, its far end and its edge") {
  // Oracle: the fan's sample centres and cell areas from the probe's geometry (line i at
  // theta_i from the virtual apex, sample j at (j + 1/2) dr along it), each in the last organ
  // that contains it. The organs sit where a wrong shortcut in the scan (a shape skipped as
  // out of reach) would lose them: 0.5 mm inside the plane's reach, at the fan's depth, at
  // the sector's edge, brought into the plane only by breathing; and one far away.
  AnatomyParams a = homogeneous();
  auto organ = [](const char* name, OrganShapeKind kind, Vector3d c, Vector3d size) {
    OrganShape o;
    o.name = o.view = name;
    o.kind = kind;
    o.center_T = c;
    o.size = size;
    return o;
  };
  const ProbeImagingParams p = convex();
  const ScanState s0 = onTop(0.015);
  const Vector3d apex = s0.p_TP - p.radius * s0.R_TP.col(0);
  const double half = 0.5 * p.sector_deg * std::numbers::pi / 180.0;
  const double edge = half - 0.02;  // [rad] just inside the sector
  a.organs = {
      organ("graze", OrganShapeKind::kEllipsoid, Vector3d(0.0, 0.0195, 0.10),
            Vector3d::Constant(0.02)),
      organ("deep", OrganShapeKind::kCapsule, Vector3d(-0.03, -0.1, 0.036), Vector3d(0.006, 0, 0)),
      organ("edge", OrganShapeKind::kBox,
            apex + (p.radius + 0.08) *
                       (std::cos(edge) * s0.R_TP.col(0) + std::sin(edge) * s0.R_TP.col(1)),
            Vector3d(0.01, 0.006, 0.008)),
      organ("breathing", OrganShapeKind::kEllipsoid, Vector3d(-0.02, 0.045, 0.12),
            Vector3d(0.025, 0.025, 0.02)),
      organ("far", OrganShapeKind::kEllipsoid, Vector3d(0.0, 0.15, 0.1), Vector3d::Constant(0.02)),
  };
  a.organs[1].to_T = Vector3d(-0.03, 0.1, 0.036);
  a.organs[2].euler = Vector3d(0.3, 0.2, 0.5);
  a.organs[3].breathing_shift_T = Vector3d(0.0, -0.035, 0.0);
  UltrasoundImager us(a, ImagingParams{}, p, sphereSkin(), 1);
  ScanState s = s0;
  s.breathing = 1.0;
  us.measure(s);
  const std::vector<double> measured(us.viewFractions().begin(), us.viewFractions().end());
  us.form(s);
  const std::vector<double> formed(us.viewFractions().begin(), us.viewFractions().end());

  const double dr = p.depth / p.samples, dtheta = 2.0 * half / p.lines;
  std::vector<double> area(a.organs.size(), 0.0);
  double fan = 0.0;
  for (int i = 0; i < p.lines; ++i) {
    REQUIRE(us.lineCoupled(i));
    const double theta = -half + (i + 0.5) * dtheta;
    const Vector3d d = std::cos(theta) * s.R_TP.col(0) + std::sin(theta) * s.R_TP.col(1);
    for (int j = 0; j < p.samples; ++j) {
      const double r = (j + 0.5) * dr;
      const double cell = (p.radius + r) * dtheta * dr;
      fan += cell;
      const Vector3d x = apex + (p.radius + r) * d;
      REQUIRE(x.norm() < kSkinRadius);  // in the skin: no air on the way
      int in = -1;
      for (std::size_t k = 0; k < a.organs.size(); ++k) {
        if (insideOrgan(a.organs[k], x, s.breathing)) in = static_cast<int>(k);
      }
      if (in >= 0) area[static_cast<std::size_t>(in)] += cell;
    }
  }
  REQUIRE(us.viewNames().size() == a.organs.size());
  for (std::size_t k = 0; k < a.organs.size(); ++k) {
    INFO(a.organs[k].name);
    CHECK(formed[k] == Approx(area[k] / fan).margin(1e-12));
    CHECK(measured[k] == formed[k]);  // the log's pass: the image pass's sums, bit for bit
    if (a.organs[k].name != "far") CHECK(area[k] / fan > 1e-4);  // each one is in the fan
  }
  CHECK(area.back() == 0.0);
}
