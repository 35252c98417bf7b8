// Static rolling resistance of one particle (completes the cdt model, contact_rolling.h).
//
// Given the particle's torque without cdt, tau_o, the sum of its contacts' cdt torques,
// tau_cdt, their capacities C = sum mu_r |Fn| R*, and the capacity-weighted mean angular
// velocity of what it touches, w_ref: if the rotation relative to w_ref that tau_o would
// leave after one step, d = w + dt/I tau_o - w_ref, can be stopped by the capacities
// (|d| <= dt/I C), the rolling torque is the one that stops it, -I d / dt (static: the
// sphere stays at rest on an incline flatter than mu_r); otherwise the contacts' cdt torques
// act as LIGGGHTS applies them (rolling).
#pragma once

#include "vec.h"

namespace dem {

inline Vec3 resolve_cdt_rolling(const Vec3& w, const Vec3& w_ref, const Vec3& tau_other,
                                const Vec3& tau_cdt, double capacity, double inv_inertia,
                                double dt) {
  if (capacity <= 0.0) return Vec3::Zero();
  const Vec3 d = w + dt * inv_inertia * tau_other - w_ref;
  if (d.norm() <= dt * inv_inertia * capacity) return -d / (dt * inv_inertia);
  return tau_cdt;
}

}  // namespace dem
