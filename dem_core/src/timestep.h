// Critical time steps of the Hertz contact, as DEM practice estimates them.
//   Rayleigh: t_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766), G = Y / (2 (1 + nu))
//   Hertz:    t_H = 2.87 (m*^2 / (R* Y*^2 v))^(1/5) for two equal spheres meeting at speed v
#pragma once

#include <cmath>

#include "materials.h"
#include "vec.h"

namespace dem {

inline double rayleigh_time(const Material& m, double r) {
  const double g = m.young / (2.0 * (1.0 + m.poisson));
  return kPi * r * std::sqrt(m.density / g) / (0.1631 * m.poisson + 0.8766);
}

inline double hertz_time(const Material& m, double r, double v) {
  const double mass = m.density * 4.0 / 3.0 * kPi * r * r * r;
  const double m_eff = mass / 2.0, r_eff = r / 2.0;
  const double y_eff = m.young / (2.0 * (1.0 - m.poisson * m.poisson));
  return 2.87 * std::pow(m_eff * m_eff / (r_eff * y_eff * y_eff * v), 0.2);
}

}  // namespace dem
