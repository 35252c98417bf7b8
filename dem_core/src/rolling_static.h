// Static rolling resistance (completes the cdt model, contact_rolling.h), pair by pair.
//
// CDT's torque -C w_r / |w_r| (C = mu_r |Fn_el| R*, the contact's capacity) cannot hold a
// contact at rest: at w_r = 0 its direction is undefined and it flips the rotation back and
// forth. So each cdt contact first asks whether it can stop its relative rotation within one
// step: with w_free the angular velocity a particle's other torques tau_o would give it after a
// step (w + dt tau_o / I), d = w_free_i - w_free_j, and C_i the summed capacity of all of i's
// cdt contacts, the contact takes the share C / C_i of i's inertia (and C / C_j of j's), so
// the torque that stops d is T = -C d / (dt (C_i / I_i + C_j / I_j)). When |T| <= C, that is
// |d| <= dt (C_i / I_i + C_j / I_j), it applies T (static: a sphere stays at rest on an
// incline flatter than mu_r); otherwise LIGGGHTS' cdt torque (rolling). Either way i receives
// T and j receives -T (Newton's third law for couples: a free pair keeps its angular
// momentum). Since the shares of a particle's contacts add up to at most one, the contacts
// together never reverse its rotation relative to its neighbours.
// A wall is a neighbour of infinite inertia moving as prescribed: a particle's wall contacts
// are taken together, with the capacity-weighted mean of their walls' angular velocities.
#pragma once

#include <cmath>

#include "contact_rolling.h"
#include "vec.h"

namespace dem {

// A particle's cdt wall contacts, summed.
struct CdtWallSums {
  Vec3 rolling = Vec3::Zero();  // their LIGGGHTS cdt torques
  Vec3 w_ref = Vec3::Zero();    // sum of capacity x the wall's angular velocity
  double capacity = 0.0;
};

// A kept couple scaled back to at most the contact's present capacity.
inline Vec3 cdt_within_capacity(const Vec3& couple, double capacity) {
  const double m2 = couple.squaredNorm();
  if (m2 <= capacity * capacity) return couple;
  return couple * (capacity / std::sqrt(m2));
}

// Couple on i of a pair contact of capacity C > 0 (j receives the opposite). `previous` is the
// couple the contact applied last step, already part of the torques w_free was predicted
// with: the contact adds what stops the relative rotation left, -C d / reach (warm start: in
// a resting packing the couples settle on the ones that balance the other torques, instead of
// each step starting from zero and leaving a creep). If the sum exceeds C the contact rolls,
// with LIGGGHTS' cdt couple.
inline Vec3 cdt_pair_torque(const Vec3& previous, const Vec3& w_free_i, const Vec3& w_free_j,
                            double capacity_i, double capacity_j, double inv_inertia_i,
                            double inv_inertia_j, double capacity, const Vec3& w_rel, double dt) {
  const Vec3 d = w_free_i - w_free_j;
  const double reach = dt * (capacity_i * inv_inertia_i + capacity_j * inv_inertia_j);
  const Vec3 held = previous - (capacity / reach) * d;
  if (held.squaredNorm() <= capacity * capacity) return held;
  return rolling_cdt_torque(w_rel, capacity);
}

// Torque on i of its wall contacts, whose total capacity is part of capacity_i > 0.
inline Vec3 cdt_wall_torque(const Vec3& w_free_i, double capacity_i, double inv_inertia_i,
                            const CdtWallSums& walls, double dt) {
  if (walls.capacity <= 0.0) return Vec3::Zero();
  const Vec3 d = w_free_i - walls.w_ref / walls.capacity;
  const double reach = dt * capacity_i * inv_inertia_i;
  if (d.norm() <= reach) return -(walls.capacity / reach) * d;
  return walls.rolling;
}

}  // namespace dem
