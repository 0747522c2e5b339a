// The ultrasound image: a B-mode picture of the patient's analytic anatomy (ultrasound_params.hpp)
// in the probe's scan plane, the x_P-y_P plane of the tip frame P (beams along x_P, the array
// along y_P). CPU only, no MuJoCo: the caller gives the probe's pose and the skin in the torso
// frame T (ultrasound_plant.hpp does that from the plant). docs/ultrasound.md states the model.
//
// Per scan line (a ray in the scan plane, from the probe's face):
//  - coupling: the line images only when its face element is at least
//    `coupling_indentation` under the skin (the skin ellipsoids of tissue.cpp, breathing);
//  - labels: analytic ray-shape intersections (ellipsoid, capsule, box) give the tissue of
//    every sample; a later shape wins where shapes overlap; outside the skin is air;
//  - echo [dB] = 20 log10(echogenicity x speckle) - attenuation + TGC + gain, where speckle is
//    a Rayleigh amplitude fixed per cube of `speckle_cell` in the tissue's own frame (it moves
//    with breathing), seeded, averaged over three samples along the line (the pulse); attenuation
//    is the round trip 2 alpha f z summed over the tissues crossed, plus the transmission loss of
//    each boundary; TGC adds 2 alpha_tgc f z back;
//  - boundaries echo `specular_gain` times their pressure reflection coefficient
//    |Z2 - Z1| / (Z2 + Z1); behind bone (20 dB/(cm MHz)) nothing comes back: the shadow;
//  - log compression: grey = 255 (echo_dB + DR) / DR, clipped;
// then scan conversion (bilinear, a table made once) to a fan-shaped 8-bit image.
// No allocation after construction.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "remedi/sim/ultrasound_params.hpp"

namespace remedi::sim {

/// A skin ellipsoid in the torso frame, axes along T's (as the scene's "abdomen", "chest").
struct SkinEllipsoid {
  Vector3d center_T = Vector3d::Zero();
  Vector3d semi_axes = Vector3d::Ones();  ///< at exhalation; breathing adds to z
};

/// The probe's pose and the patient's breathing at one instant, in the torso frame.
struct ScanState {
  Matrix3d R_TP = Matrix3d::Identity();  ///< tip frame P in T
  Vector3d p_TP = Vector3d::Zero();      ///< tip P (the face's centre) in T [m]
  double breathing = 0.0;                ///< fraction of full inhalation, 0..1 (organs shift by it)
  double skin_rise = 0.0;                ///< the skin ellipsoids' z growth at this instant [m]
};

class UltrasoundImager {
 public:
  UltrasoundImager(const AnatomyParams& anatomy, const ImagingParams& imaging,
                   const ProbeImagingParams& probe, std::vector<SkinEllipsoid> skins,
                   std::uint64_t seed);

  /// Forms the image (image()) and the coupling and view fractions.
  void form(const ScanState& s);
  /// Only the coupling and view fractions (no speckle, no image): cheaper, for the log.
  void measure(const ScanState& s);

  int width() const { return width_; }
  int height() const { return height_; }
  /// Row-major, width() x height(), 0 outside the fan.
  std::span<const std::uint8_t> image() const { return image_; }
  /// Fraction of scan lines that are coupled, 0..1.
  double coupled() const { return coupled_; }
  /// Per view group (viewNames()), the fraction of the fan's area it fills where the image
  /// has signal (coupled lines, before a shadow), 0..1.
  std::span<const std::string> viewNames() const { return view_names_; }
  std::span<const double> viewFractions() const { return view_fraction_; }
  /// Whether line i (0 .. lines-1, from -y_P to +y_P) was coupled at the last form/measure.
  bool lineCoupled(int i) const { return line_coupled_[static_cast<std::size_t>(i)] != 0; }

  /// The scan plane point of pixel (col, row)'s centre: u along y_P, v along x_P, from P [m].
  Eigen::Vector2d pixelToPlane(int col, int row) const;
  /// True where pixel (col, row) lies in the fan.
  bool inFan(int col, int row) const;
  /// The scan plane point (u, v) in the torso frame.
  Vector3d planeToTorso(const ScanState& s, const Eigen::Vector2d& uv) const;
  /// Pixel size [m] (square pixels).
  double pixelSize() const { return pixel_; }
  /// Depth [m] below the face, along x_P, of row `row`'s centre.
  double rowDepth(int row) const { return v_min_ + (row + 0.5) * pixel_; }

  const ProbeImagingParams& probe() const { return probe_; }

 private:
  struct Shape {
    OrganShapeKind kind;
    Matrix3d R;     // shape frame in T
    Vector3d c;     // centre (capsule: end a) at exhalation
    Vector3d axis;  // capsule: unit axis a->b
    double length;  // capsule: |b - a|
    Vector3d size;
    Vector3d shift;  // at full inhalation
    int tissue;
    int view;
    Vector3d bound_c = Vector3d::Zero();  // a sphere round the shape at exhalation, with a margin
    double bound_r = 0.0;
  };
  void scan(const ScanState& s, bool with_image);
  void measureLine();  // the view fractions of the line whose spans_ scan() made
  void lineGeometry(const ScanState& s, int i, Vector3d& origin, Vector3d& dir,
                    Vector3d& element) const;
  // c: the shape's centre (capsule: end a) moved by this scan's breathing, c + breathing shift;
  // end: a capsule's end b, c + axis length
  bool intersect(const Shape& sh, const Vector3d& c, const Vector3d& end, const Vector3d& o,
                 const Vector3d& d, double& t0, double& t1) const;
  // Whether p is more than probe_.coupling_indentation under the skins (their union, z
  // semi-axes raised by `rise`), without the skins after the first one that decides it
  bool coupledAt(const Vector3d& p, double rise) const;

  AnatomyParams anatomy_;
  ImagingParams imaging_;
  ProbeImagingParams probe_;
  std::vector<SkinEllipsoid> skins_;
  std::uint64_t seed_;
  std::vector<Shape> shapes_;
  std::vector<std::string> view_names_;
  std::vector<double> view_fraction_;
  // per tissue: echo [dB] (or a large negative for anechoic), round-trip loss per sample
  // [dB], occupancy threshold of a speckle cell (32-bit)
  std::vector<float> echo_db_, loss_per_sample_db_;
  std::vector<std::uint32_t> occupancy_;
  std::vector<float> speckle_lin_;  // 4096 Rayleigh quantiles, mean amplitude 1
  // one line's samples: echo amplitude (echogenicity x speckle), gain - attenuation + TGC
  // [dB], boundary echo [dB]
  std::vector<float> amp_, base_db_, boundary_db_;
  int lines_ = 0, samples_ = 0;
  double dr_ = 0.0;  // sample spacing [m]
  double half_sector_ = 0.0;
  std::vector<double> line_cos_, line_sin_;  // line i's direction in the scan plane
  // At this scan: the shapes whose bounding sphere meets the fan's, in order (reserved: no
  // allocation), and per shape the centres moved by breathing (bound_c, c, capsule end b),
  // computed once per scan with the expressions each line used, so with the same bits.
  std::vector<int> near_;
  std::vector<Vector3d> bound_now_, c_now_, end_now_;
  struct Span {
    int j0, j1, label;  // samples j0..j1 painted with the label
  };
  std::vector<Span> spans_;  // one line's, in painting order (reserved: no allocation)
  std::vector<int> labels_;  // shape index per sample of one line, -1 background, -2 air
  std::vector<std::uint8_t> lines_grey_;  // lines x samples
  std::vector<std::uint8_t> line_coupled_;
  std::vector<double> sample_area_;  // area of sample j of a line [m^2]
  double fan_area_ = 0.0;
  double coupled_ = 0.0;
  // scan conversion
  int width_ = 0, height_ = 0;
  double pixel_ = 0.0, u_max_ = 0.0, v_min_ = 0.0;
  struct PixelMap {
    std::uint32_t base;    // line i0 * samples + sample j0, or UINT32_MAX outside
    std::uint16_t wi, wj;  // bilinear weights of i0+1 and j0+1, x 65536... in 1/256
  };
  std::vector<PixelMap> map_;
  std::vector<std::uint8_t> image_;
};

}  // namespace remedi::sim
