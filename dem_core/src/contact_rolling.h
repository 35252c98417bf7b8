// Rolling resistance (LIGGGHTS `rolling_friction cdt` and `epsd2`, with `torsionTorque on`):
// both act on the relative angular velocity w_r = w_i - w_j and return the torque on i (j
// receives the opposite).
//  cdt:   T = -mu_r |Fn_el| R* w_r / |w_r|, a constant directional torque, while the contact
//         rolls. CDT alone cannot hold a sphere at rest (at w_r = 0 its direction is undefined
//         and it flips the rotation back and forth: the chatter it is known for), so each contact
//         also reports its capacity mu_r |Fn_el| R*, and the static case is resolved contact by
//         contact once every other torque is known (see rolling_static.h): a contact that can
//         stop its relative rotation within a step does, with equal and opposite torques.
//  epsd2: an elastic-plastic spring on the relative rotation, k_r = k_t R*^2 (Iwashita & Oda),
//         increments -k_r w_r dt, capped at mu_r |Fn_el| R*; no viscous part.
#pragma once

#include <cmath>

#include "vec.h"

namespace dem {

constexpr int kRollingHistorySize = 3;

inline double rolling_cdt_capacity(double mu_r, double fn_elastic, double r_eff) {
  return mu_r * std::fabs(fn_elastic) * r_eff;
}

inline Vec3 rolling_cdt_torque(const Vec3& w_shear, double capacity) {
  const double w = w_shear.norm();
  if (w <= 0.0 || capacity <= 0.0) return Vec3::Zero();
  return -capacity / w * w_shear;
}

inline Vec3 rolling_epsd2_torque(Vec3& history, const Vec3& w_shear, double kt, double mu_r,
                                 double fn_elastic, double r_eff, double dt) {
  if (mu_r <= 0.0) return Vec3::Zero();
  history -= kt * r_eff * r_eff * w_shear * dt;
  const double cap = mu_r * std::fabs(fn_elastic) * r_eff;
  const double mag = history.norm();
  if (mag > cap && mag > 0.0) history *= cap / mag;
  return history;
}

}  // namespace dem
