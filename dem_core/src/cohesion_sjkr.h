// Simplified JKR cohesion (LIGGGHTS `cohesion sjkr`): an attractive normal force k_c A, with
// k_c the cohesion energy density and A the area of the contact circle of the two overlapping
// spheres (sphere-sphere) or of the sphere cut by the wall plane (sphere-wall).
#pragma once

#include "vec.h"

namespace dem {

inline double contact_area_spheres(double dist, double ri, double rj) {
  const double q = (dist - ri - rj) * (dist + ri - rj) * (dist - ri + rj) * (dist + ri + rj);
  return -kPi / 4.0 * q / (dist * dist);
}

inline double contact_area_wall(double overlap, double r) {
  return kPi * (2.0 * r * overlap - overlap * overlap);
}

inline double sjkr_force(double cohesion, double area) { return cohesion * area; }

}  // namespace dem
