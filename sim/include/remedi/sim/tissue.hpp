// The probe-skin contact: a nonlinear, physically parameterised tissue law applied to the
// probe through MuJoCo, because MuJoCo's own soft contact (solref/solimp) is acceleration
// based and depends on the effective mass of whatever touches it, so it cannot give a
// force-indentation law in N per mm by itself (DESIGN.md).
//
// Law (Hunt-Crossley):  F_n = k d^n + lambda d^n d',  F_n >= 0, with d the indentation of the
// probe tip into the skin along the skin's outward normal [m] and d' its rate [m/s].
// Gel friction:         F_t = -mu F_n v_t / max(|v_t|, v_slip), a regularised Coulomb law.
// The skin is the surface of the patient's ellipsoids ("abdomen", "chest"), which breathe
// along their normal. The probe's geoms do not collide with the patient; the arm's links do.
#pragma once

#include <array>
#include <string>

#include "remedi/sim/plant.hpp"
#include "remedi/sim/tissue_params.hpp"

namespace remedi::sim {

/// The skin regions: the index of ContactTruth::region, signedDistance() and normalForce(),
/// one per ellipsoid of the scene ("abdomen", "chest").
namespace skin_region {
inline constexpr int kAbdomen = 0;
inline constexpr int kChest = 1;
inline constexpr int kCount = 2;
}  // namespace skin_region

/// Ground truth of the contact at the last step, for logs and tests.
struct ContactTruth {
  bool in_contact = false;
  int region = -1;                         ///< a skin_region:: index, -1 none
  double indentation = 0.0;                ///< d [m]
  double indentation_rate = 0.0;           ///< d' [m/s]
  Vector3d normal_S0 = Vector3d::UnitZ();  ///< skin's outward normal at the contact
  Vector3d f_S0 = Vector3d::Zero();        ///< force the patient exerts on the probe [N]
  Vector3d p_S0 = Vector3d::Zero();        ///< where it acts (the probe tip) [m]
};

class TissueContact : public StepHook {
 public:
  /// Resolves the skin geoms, the probe body and tip site in `plant`, removes rigid
  /// probe-patient contacts, and registers itself as the plant's step hook.
  TissueContact(Plant& plant, const PatientParams& params);
  ~TissueContact() override;
  TissueContact(const TissueContact&) = delete;
  TissueContact& operator=(const TissueContact&) = delete;

  /// Called by the plant before every step: moves the skin (breathing), computes the law
  /// and applies it to the probe body as xfrc_applied.
  void beforeStep(Plant& plant) override;

  /// A force [N] in S0 that someone (the assistant, in Hand Lead) applies at the probe tip,
  /// on top of the patient's; zero to stop pushing.
  void setPush(const Vector3d& f_S0) { push_S0_ = f_S0; }
  const Vector3d& push() const { return push_S0_; }

  const ContactTruth& truth() const { return truth_; }
  const PatientParams& params() const { return params_; }
  /// Breathing displacement of the skin along its normal at time t [m], in [0, amplitude].
  double breathing(double t) const;
  /// The patient moves beyond breathing (issue 15): from t0 the skin steps by `shift` [m]
  /// along its normal (up > 0), a quintic rise over kShiftRise; shifts add up.
  void shift(double t0, double shift_m);
  /// A cough from t0: the skin rises by up to `amplitude` [m], a raised-cosine pulse of
  /// `duration` [s]. A new cough replaces one still going on.
  void cough(double t0, double amplitude_m, double duration_s);
  /// The skin's displacement along its normal from the patient's own motion at t [m].
  double motion(double t) const;
  static constexpr double kShiftRise = 0.05;  ///< [s]
  /// Signed distance from p to region r's skin (negative inside), first order in the
  /// ellipsoid's implicit function, exact on its principal axes; fills the outward normal.
  double signedDistance(int region, const Vector3d& p_S0, double t, Vector3d& normal_S0) const;
  /// The law itself: normal force [N] for indentation d [m] and rate d' [m/s] in region r.
  double normalForce(int region, double d, double d_dot) const;

 private:
  // signedDistance() with the skin raised by `rise` [m] (breathing(t) + motion(t)).
  double signedDistanceRaised(int region, const Vector3d& p_S0, double rise,
                              Vector3d& normal_S0) const;
  Vector3d contactForce(const mjModel* m, mjData* d, int region, double depth,
                        const Vector3d& normal);
  void applyAtTip(mjData* d, const Vector3d& p_tip, const Vector3d& f);

  static constexpr int kRegions = skin_region::kCount;
  Plant& plant_;
  PatientParams params_;
  std::array<int, kRegions> geom_{};
  std::array<Vector3d, kRegions> semi_axes_{};  // at rest (exhaled)
  int probe_body_ = -1;
  int tip_site_ = -1;
  Vector3d push_S0_ = Vector3d::Zero();
  double last_indentation_ = 0.0;
  // The patient's motion: shifts done (settled) and the one rising, the cough going on.
  double shift_settled_ = 0.0, shift_rising_ = 0.0, shift_t0_ = 0.0;
  double cough_amplitude_ = 0.0, cough_t0_ = 0.0, cough_duration_ = 0.0;
  int last_region_ = -1;
  ContactTruth truth_;
};

}  // namespace remedi::sim
