// The ultrasound image of the plant's probe: the torso frame T is the MJCF body "patient",
// the skin is its ellipsoids "abdomen" and "chest" (breathing as TissueContact moves them),
// the probe's scan plane the x_P-y_P plane of site "tip" (ultrasound.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "remedi/sim/plant.hpp"
#include "remedi/sim/tissue.hpp"
#include "remedi/sim/ultrasound.hpp"

namespace remedi::sim {

/// The skin ellipsoids of `plant`'s patient, in its torso frame, at exhalation.
std::vector<SkinEllipsoid> skinEllipsoids(const Plant& plant);

/// The scan state now: the tip's pose in T, the breathing phase of `tissue`.
ScanState scanState(const Plant& plant, const TissueContact& tissue);

/// The probe that `imaging.probe` names (convex or phased); throws std::invalid_argument.
const ProbeImagingParams& selectedProbe(const ImagingParams& imaging);

/// An imager for `plant`'s patient, with the probe that `imaging.probe` names.
UltrasoundImager makeImager(const Plant& plant, const PatientParams& patient, std::uint64_t seed);

}  // namespace remedi::sim
