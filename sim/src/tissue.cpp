#include "remedi/sim/tissue.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace remedi::sim {
namespace {

// The scene's skin ellipsoids, by skin_region index.
constexpr std::array<const char*, skin_region::kCount> kRegionGeoms = {"abdomen", "chest"};

const TissueParams& tissueOf(const PatientParams& p, int region) {
  return region == skin_region::kAbdomen ? p.abdomen : p.chest;
}

}  // namespace

TissueContact::TissueContact(Plant& plant, const PatientParams& params)
    : plant_(plant), params_(params) {
  const mjModel* m = plant.model();
  for (int r = 0; r < kRegions; ++r) {
    geom_[r] = plant.id(mjOBJ_GEOM, kRegionGeoms[r]);
    if (m->geom_type[geom_[r]] != mjGEOM_ELLIPSOID) {
      throw PlantError(std::string("geom '") + kRegionGeoms[r] +
                       "': expected an ellipsoid (the skin's shape), got another type");
    }
    semi_axes_[r] = Eigen::Map<const Vector3d>(m->geom_size + 3 * geom_[r]);
  }
  probe_body_ = plant.id(mjOBJ_BODY, "probe");
  tip_site_ = plant.id(mjOBJ_SITE, "tip");
  // The tissue law replaces rigid contact between the probe and the patient.
  const int patient = plant.id(mjOBJ_BODY, "patient");
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != probe_body_) continue;
    for (int p = 0; p < m->ngeom; ++p) {
      if (m->geom_bodyid[p] != patient) continue;
      if ((m->geom_contype[g] & m->geom_conaffinity[p]) ||
          (m->geom_contype[p] & m->geom_conaffinity[g])) {
        throw PlantError(std::string("geom '") + mj_id2name(m, mjOBJ_GEOM, g) +
                         "': expected the probe not to collide rigidly with the patient, got "
                         "contype/conaffinity that let it touch '" +
                         mj_id2name(m, mjOBJ_GEOM, p) + "'");
      }
    }
  }
  plant.setStepHook(this);
}

TissueContact::~TissueContact() {
  plant_.setStepHook(nullptr);
}

double TissueContact::breathing(double t) const {
  // Smooth rise and fall between exhaled (0) and inhaled (amplitude).
  return 0.5 * params_.breathing_amplitude *
         (1.0 - std::cos(2.0 * std::numbers::pi * params_.breathing_rate * t));
}

void TissueContact::shift(double t0, double shift_m) {
  shift_settled_ += shift_rising_;  // a shift still rising completes at once
  shift_rising_ = shift_m;
  shift_t0_ = t0;
}

void TissueContact::cough(double t0, double amplitude_m, double duration_s) {
  cough_amplitude_ = amplitude_m;
  cough_t0_ = t0;
  cough_duration_ = duration_s;
}

double TissueContact::motion(double t) const {
  double z = shift_settled_;
  if (shift_rising_ != 0.0) {
    const double s = std::clamp((t - shift_t0_) / kShiftRise, 0.0, 1.0);
    z += shift_rising_ * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
  }
  if (cough_amplitude_ > 0.0 && t >= cough_t0_ && t <= cough_t0_ + cough_duration_) {
    z += 0.5 * cough_amplitude_ *
         (1.0 - std::cos(2.0 * std::numbers::pi * (t - cough_t0_) / cough_duration_));
  }
  return z;
}

double TissueContact::signedDistance(int region, const Vector3d& p_S0, double t,
                                     Vector3d& normal_S0) const {
  return signedDistanceRaised(region, p_S0, breathing(t) + motion(t), normal_S0);
}

double TissueContact::signedDistanceRaised(int region, const Vector3d& p_S0, double rise,
                                           Vector3d& normal_S0) const {
  const mjData* d = plant_.data();
  const int g = geom_[region];
  const Vector3d c = Eigen::Map<const Vector3d>(d->geom_xpos + 3 * g);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
  Vector3d s = semi_axes_[region];
  s.z() += rise;
  const Vector3d p_local = R.transpose() * (p_S0 - c);
  const Vector3d scaled = p_local.cwiseQuotient(s);
  const double g_value = scaled.norm();
  if (g_value < 1e-12) {  // at the centre: any direction, deep inside
    normal_S0 = R.col(2);
    return -s.minCoeff();
  }
  // g(p) = |p ./ s| is 1 on the surface; (g - 1) / |grad g| is the distance to first order.
  const Vector3d grad = scaled.cwiseQuotient(s) / g_value;
  normal_S0 = R * grad.normalized();
  return (g_value - 1.0) / grad.norm();
}

double TissueContact::normalForce(int region, double depth, double depth_rate) const {
  if (depth <= 0.0) return 0.0;
  const TissueParams& tissue = tissueOf(params_, region);
  const double dn = std::pow(depth, tissue.exponent);
  // Hunt-Crossley pulls back only as long as the tissue can: never adhesive.
  return std::max(0.0, tissue.stiffness * dn + tissue.damping * dn * depth_rate);
}

void TissueContact::beforeStep(Plant& plant) {
  const mjModel* m = plant.model();
  mjData* d = plant.data();
  const double t = d->time;
  // Breathing: the skin ellipsoids grow along their normal axis (also what renders show).
  const double rise = breathing(t) + motion(t);
  for (int r = 0; r < kRegions; ++r) {
    Vector3d size = semi_axes_[r];
    size.z() += rise;
    plant.setEllipsoidSize(geom_[r], size);
  }
  const Vector3d p_tip = Eigen::Map<const Vector3d>(d->site_xpos + 3 * tip_site_);
  int region = -1;
  double distance = 0.0;
  Vector3d normal = Vector3d::UnitZ();
  for (int r = 0; r < kRegions; ++r) {
    Vector3d n;
    const double sd = signedDistanceRaised(r, p_tip, rise, n);
    if (region < 0 || sd < distance) {
      region = r;
      distance = sd;
      normal = n;
    }
  }
  const double depth = -distance;
  truth_ = ContactTruth{};
  truth_.p_S0 = p_tip;
  truth_.normal_S0 = normal;
  Vector3d f = Vector3d::Zero();
  if (depth <= 0.0) {
    last_indentation_ = 0.0;
    last_region_ = -1;
  } else {
    f = contactForce(m, d, region, depth, normal);
  }
  applyAtTip(d, p_tip, f + push_S0_);
}

Vector3d TissueContact::contactForce(const mjModel* m, mjData* d, int region, double depth,
                                     const Vector3d& normal) {
  const double dt = m->opt.timestep;
  // The indentation is the depth under the union of the skin ellipsoids (the deepest one),
  // continuous where the tip passes from one to the other, so its rate is too: restarting
  // from 0 when the region changed made the damping term a one-tick spike of 10-250 N.
  const double depth_rate = (depth - last_indentation_) / dt;
  last_indentation_ = depth;
  last_region_ = region;

  const double fn = normalForce(region, depth, depth_rate);
  // Tip velocity (world frame) for the tangential gel friction.
  mjtNum velocity[6];
  mj_objectVelocity(m, d, mjOBJ_SITE, tip_site_, velocity, 0);
  const Vector3d v(velocity[3], velocity[4], velocity[5]);
  const Vector3d v_t = v - v.dot(normal) * normal;
  const TissueParams& tissue = tissueOf(params_, region);
  const Vector3d ft = -tissue.friction * fn * v_t / std::max(v_t.norm(), params_.slip_velocity);
  const Vector3d f = fn * normal + ft;
  truth_.in_contact = true;
  truth_.region = region;
  truth_.indentation = depth;
  truth_.indentation_rate = depth_rate;
  truth_.f_S0 = f;
  return f;
}

void TissueContact::applyAtTip(mjData* d, const Vector3d& p_tip, const Vector3d& f) {
  // xfrc_applied acts at the body's centre of mass: carry the moment of the contact point.
  double* xfrc = d->xfrc_applied + 6 * probe_body_;
  const Vector3d com = Eigen::Map<const Vector3d>(d->xipos + 3 * probe_body_);
  const Vector3d torque = (p_tip - com).cross(f);
  for (int k = 0; k < 3; ++k) {
    xfrc[k] = f[k];
    xfrc[3 + k] = torque[k];
  }
}

}  // namespace remedi::sim
