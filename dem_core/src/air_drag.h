// Drag of a sphere in air moving at u: F = 1/2 rho_a Cd(Re) pi r^2 |u - v| (u - v), with the
// Schiller-Naumann law Cd = 24/Re (1 + 0.15 Re^0.687) for Re <= 1000 and Cd = 0.44 above,
// Re = rho_a |u - v| 2r / mu_a. Written as a Stokes factor so Re -> 0 is exact and safe.
#pragma once

#include <cmath>

#include "vec.h"

namespace dem {

struct Air {
  bool enabled = false;
  double density = 1.2;      // kg/m^3
  double viscosity = 1.8e-5; // Pa s
  Vec3 velocity = Vec3::Zero();
};

inline double drag_coefficient(double re) {
  if (re <= 0.0) return INFINITY;
  return re <= 1000.0 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44;
}

inline Vec3 drag_force(const Air& air, const Vec3& v, double r) {
  const Vec3 rel = air.velocity - v;
  const double speed = rel.norm();
  const double re = air.density * speed * 2.0 * r / air.viscosity;
  double factor;  // F = factor * rel
  if (re <= 1000.0) {
    factor = 3.0 * kPi * air.viscosity * 2.0 * r * (1.0 + 0.15 * std::pow(re, 0.687));
  } else {
    factor = 0.5 * air.density * 0.44 * kPi * r * r * speed;
  }
  return factor * rel;
}

}  // namespace dem
