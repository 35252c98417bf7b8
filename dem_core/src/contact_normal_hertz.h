// Hertz normal contact with restitution damping (LIGGGHTS `model hertz`):
//   kn = 4/3 Y* sqrt(R* dn),  Sn = 2 Y* sqrt(R* dn),  gamma_n = -2 sqrt(5/6) beta sqrt(Sn m*)
//   kt = St = 8 G* sqrt(R* dn),                    gamma_t = -2 sqrt(5/6) beta sqrt(St m*)
//   Fn = kn dn - gamma_n vn   (no clamp of the attractive tail: LIGGGHTS' default, and the
//   choice that makes the measured restitution equal the configured one)
#pragma once

#include <cmath>

#include "materials.h"

namespace dem {

struct HertzCoefficients {
  double kn;       // normal stiffness at this overlap [N/m]
  double gamma_n;  // normal damping [kg/s]
  double kt;       // tangential stiffness [N/m]
  double gamma_t;  // tangential damping [kg/s]
};

inline HertzCoefficients hertz_coefficients(double overlap, double r_eff, double m_eff,
                                            const PairParams& p) {
  constexpr double k2sqrt56 = 1.8257418583505537;  // 2 sqrt(5/6)
  const double root = std::sqrt(r_eff * overlap);
  const double sn = 2.0 * p.y_eff * root;
  HertzCoefficients c;
  c.kn = (4.0 / 3.0) * p.y_eff * root;
  c.kt = 8.0 * p.g_eff * root;
  c.gamma_n = -k2sqrt56 * p.beta * std::sqrt(sn * m_eff);
  // sqrt(St m*) = sqrt(Sn m*) sqrt(St / Sn), and St / Sn = 4 G* / Y* is the pair's constant.
  c.gamma_t = c.gamma_n * p.sqrt_st_over_sn;
  return c;
}

}  // namespace dem
