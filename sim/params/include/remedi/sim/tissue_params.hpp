// Parameters of the patient (models/patient.yaml): the tissue law of each skin region and the
// breathing. Plain data, no MuJoCo: the scenario format reads them
// (scenarios/src/params_yaml.cpp), the tissue contact uses them (tissue.hpp, which states
// the law).
#pragma once

#include "remedi/sim/ultrasound_params.hpp"

namespace remedi::sim {

/// Tissue of one skin region.
struct TissueParams {
  double stiffness = 5443.0;  ///< k [N/m^n]
  double exponent = 1.5;      ///< n [-]
  double damping = 2500.0;    ///< lambda [N s/m^(n+1)], the Hunt-Crossley damping
  double friction = 0.1;      ///< mu of ultrasound gel on skin [-]
};

struct PatientParams {
  TissueParams abdomen;
  TissueParams chest{21500.0, 1.5, 10000.0, 0.1};
  double breathing_amplitude = 0.004;  ///< peak-to-peak rise of the skin [m]
  double breathing_rate = 0.25;        ///< breaths per second [Hz] (15 per minute)
  double slip_velocity = 0.01;         ///< friction regularisation v_slip [m/s]
  AnatomyParams anatomy;               ///< the inside, for the ultrasound image
  ImagingParams imaging;               ///< the probes' imaging geometry and the image chain
};

}  // namespace remedi::sim
