// Tangential history spring with Coulomb cap (LIGGGHTS `tangential history`).
// The shear displacement is the time integral of the tangential velocity at the contact; it is
// kept in the current tangent plane (rotated, magnitude preserved) as the normal turns. When the
// spring force exceeds mu |Fn| the displacement is shortened to the Coulomb limit and the
// force is the capped spring force alone (sliding), otherwise spring plus dashpot (sticking).
#pragma once

#include "vec.h"

namespace dem {

constexpr int kTangentialHistorySize = 3;

inline Vec3 tangential_history_force(Vec3& shear, const Vec3& vt, const Vec3& n, double kt,
                                     double gamma_t, double mu, double fn_abs, double dt) {
  const double old_mag2 = shear.squaredNorm();
  if (old_mag2 > 0.0) {
    shear -= shear.dot(n) * n;
    const double new_mag2 = shear.squaredNorm();
    if (new_mag2 > 0.0) shear *= std::sqrt(old_mag2 / new_mag2);
  }
  shear += vt * dt;
  const double spring = kt * shear.norm();
  const double limit = mu * fn_abs;
  if (spring > limit) {
    if (spring > 0.0) shear *= limit / spring;
    return -kt * shear;
  }
  return -kt * shear - gamma_t * vt;
}

}  // namespace dem
