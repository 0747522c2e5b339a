#include "remedi/sim/ultrasound_plant.hpp"

#include <stdexcept>

namespace remedi::sim {

std::vector<SkinEllipsoid> skinEllipsoids(const Plant& plant) {
  const mjModel* m = plant.model();
  const int patient = plant.id(mjOBJ_BODY, "patient");
  std::vector<SkinEllipsoid> skins;
  for (const char* name : {"abdomen", "chest"}) {
    const int g = plant.id(mjOBJ_GEOM, name);
    if (m->geom_bodyid[g] != patient) {
      throw PlantError(std::string("geom '") + name + "': expected a geom of body 'patient'");
    }
    SkinEllipsoid s;
    s.center_T = Eigen::Map<const Vector3d>(m->geom_pos + 3 * g);
    s.semi_axes = Eigen::Map<const Vector3d>(m->geom_size + 3 * g);
    skins.push_back(s);
  }
  return skins;
}

ScanState scanState(const Plant& plant, const TissueContact& tissue) {
  const mjData* d = plant.data();
  const int patient = plant.id(mjOBJ_BODY, "patient");
  const Vector3d p_S0T = Eigen::Map<const Vector3d>(d->xpos + 3 * patient);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_S0T(d->xmat + 9 * patient);
  const Isometry3d X_S0P = plant.X_S0_P();
  ScanState s;
  s.R_TP = R_S0T.transpose() * X_S0P.linear();
  s.p_TP = R_S0T.transpose() * (X_S0P.translation() - p_S0T);
  const double rise = tissue.breathing(plant.time());
  const double amplitude = tissue.params().breathing_amplitude;
  s.skin_rise = rise;
  s.breathing = amplitude > 0.0 ? rise / amplitude : 0.0;
  return s;
}

const ProbeImagingParams& selectedProbe(const ImagingParams& imaging) {
  if (imaging.probe == "convex") return imaging.convex;
  if (imaging.probe == "phased") return imaging.phased;
  throw std::invalid_argument("imaging.probe: expected convex or phased, got " + imaging.probe);
}

UltrasoundImager makeImager(const Plant& plant, const PatientParams& patient, std::uint64_t seed) {
  return UltrasoundImager(patient.anatomy, patient.imaging, selectedProbe(patient.imaging),
                          skinEllipsoids(plant), seed);
}

}  // namespace remedi::sim
