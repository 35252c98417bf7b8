// Tangential history spring with Coulomb cap (LIGGGHTS `tangential history`).
// The shear displacement is the time integral of the tangential velocity at the contact; it is
// kept in the current tangent plane (rotated, magnitude preserved) as the normal turns. When the
// spring force exceeds mu |Fn| the displacement is shortened to the Coulomb limit and the
// force is the capped spring force alone (sliding), otherwise spring plus dashpot (sticking).
#pragma once

#include <cmath>

#include "vec.h"

namespace dem {

constexpr int kTangentialHistorySize = 3;

// sqrt(1 / (1 - e)): the factor that restores the length of a vector whose component along the
// new normal, a share e of its squared length, was just removed. The normal turns by about
// v_t dt / R per step, so e is ~1e-6 or less in nearly every contact: there the series (its
// first omitted term, 5/16 e^3, is below the rounding of a double) saves the sqrt.
inline double restore_length_factor(double e) {
  if (e < 1e-6) return 1.0 + e * (0.5 + 0.375 * e);
  return std::sqrt(1.0 / (1.0 - e));
}

inline Vec3 tangential_history_force(Vec3& shear, const Vec3& vt, const Vec3& n, double kt,
                                     double gamma_t, double mu, double fn_abs, double dt) {
  const double old_mag2 = shear.squaredNorm();
  if (old_mag2 > 0.0) {
    const double along = shear.dot(n);
    shear -= along * n;
    const double e = along * along / old_mag2;
    if (e < 1.0) shear *= restore_length_factor(e);
  }
  shear += vt * dt;
  // Compared squared: a sticking contact (most of those in a resting bed) needs no sqrt.
  const double spring2 = kt * kt * shear.squaredNorm();
  const double limit = mu * fn_abs;
  if (spring2 > limit * limit) {
    shear *= limit / std::sqrt(spring2);
    return -kt * shear;
  }
  return -kt * shear - gamma_t * vt;
}

}  // namespace dem
