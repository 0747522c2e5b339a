// Parameters of the ultrasound image (models/patient.yaml, sections `anatomy` and
// `imaging`): the patient's inside as analytic shapes in the torso frame T (the MJCF body
// "patient") with their acoustic properties, and the probes' imaging geometry. Plain data, no
// MuJoCo: the scenario format reads them (scenarios/src/anatomy_yaml.cpp), the image
// formation uses them (sim/ultrasound.hpp, which states the model; docs/ultrasound.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "remedi/controller/types.hpp"

namespace remedi::sim {

/// Acoustic properties of one tissue.
struct AcousticTissue {
  std::string name;
  double echogenicity = 1.0;       ///< mean scatter amplitude, relative to liver = 1 [-]
  double scatterer_density = 20.0; ///< scatterers per mm^3 (speckle is fully developed above ~10 per cell)
  double attenuation = 0.5;        ///< [dB/(cm MHz)], one way
  double impedance = 1.63;         ///< acoustic impedance [MRayl]; boundaries reflect by its jump
  bool reflector = false;          ///< bone: a bright surface, and (with its attenuation) a shadow
  bool anechoic = false;           ///< fluid: no scatterers (bile, blood, urine)
};

enum class OrganShapeKind : std::uint8_t { kEllipsoid, kCapsule, kBox };

/// One analytic shape of the anatomy, in the torso frame T, at exhalation.
struct OrganShape {
  std::string name;      ///< its `us_view_<view>` group is `view`
  std::string view;      ///< the organ it belongs to (several shapes: "rib", "heart")
  int tissue = 0;        ///< index into AnatomyParams::tissues
  OrganShapeKind kind = OrganShapeKind::kEllipsoid;
  Vector3d center_T = Vector3d::Zero();  ///< ellipsoid and box centre; capsule: one end [m]
  Vector3d to_T = Vector3d::Zero();      ///< capsule: the other end [m]
  Vector3d size = Vector3d::Zero();      ///< semi-axes / half-sizes [m]; capsule: radius in x
  Vector3d euler = Vector3d::Zero();     ///< orientation, intrinsic x-y-z like MJCF euler [rad]
  Vector3d breathing_shift_T = Vector3d::Zero();  ///< displacement at full inhalation [m]
};

/// The patient's inside: tissues, and shapes painted in order (a later shape wins where they
/// overlap: the gallbladder in the liver, the chambers in the heart). Outside every shape but
/// inside the skin is the `background` tissue.
struct AnatomyParams {
  std::vector<AcousticTissue> tissues;
  std::vector<OrganShape> organs;
  int background = 0;  ///< index into tissues
};

enum class ProbeKind : std::uint8_t { kConvex, kPhased };

/// The imaging geometry of a probe. The scan plane is the x_P-y_P plane of the tip frame P:
/// beams go along x_P (out of the face), the array and the image's width along y_P.
struct ProbeImagingParams {
  ProbeKind kind = ProbeKind::kConvex;
  double frequency = 3.5e6;       ///< centre frequency [Hz]
  double sector_deg = 65.0;       ///< field of view [deg]
  double depth = 0.16;            ///< imaging depth below the face [m]
  double radius = 0.05;           ///< convex: the face's radius of curvature [m]
  double aperture = 0.02;         ///< phased: the array's length along y_P [m]
  int lines = 128;                ///< scan lines
  int samples = 320;              ///< samples per line
  double coupling_indentation = 0.0005;  ///< a face element images when it is this deep [m]
};

/// The image chain after the beams.
struct ImagingParams {
  bool enabled = false;            ///< log columns us_* and video picture (a scenario sets it)
  std::string probe = "convex";    ///< which of `probes` is on the arm: convex or phased
  ProbeImagingParams convex;
  ProbeImagingParams phased{ProbeKind::kPhased, 2.5e6, 90.0, 0.16, 0.0, 0.02, 128, 320, 0.0005};
  double tgc_attenuation = 0.5;    ///< time-gain compensation: it undoes this [dB/(cm MHz)]
  double dynamic_range_db = 60.0;  ///< log compression: grey 0..255 spans this [dB]
  double gain_db = -24.0;          ///< liver's mean echo at the face sits this far below white
  double specular_gain = 30.0;     ///< boundary echo = this x the pressure reflection coefficient
  double speckle_cell = 0.0008;    ///< speckle grain: one Rayleigh value per cube of this side [m]
  int width = 256;                 ///< image [px]
  int height = 256;
  double log_rate = 30.0;          ///< us_* log columns are computed at this rate [Hz], held between
};

}  // namespace remedi::sim
