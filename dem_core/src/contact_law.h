// The contact law: Hertz normal, SJKR cohesion, history tangential, rolling resistance, in
// that order (LIGGGHTS' order), for one contact with its geometry already known. Pure: all it
// touches is its arguments, so it is shared by particle-particle and particle-wall contacts
// and testable alone.
#pragma once

#include "cohesion_sjkr.h"
#include "contact_normal_hertz.h"
#include "contact_rolling.h"
#include "contact_tangential_history.h"
#include "materials.h"
#include "vec.h"

namespace dem {

struct ContactHistory {
  Vec3 shear = Vec3::Zero();
  Vec3 rolling = Vec3::Zero();
  void reset() {
    shear.setZero();
    rolling.setZero();
  }
};

struct ContactInput {
  Vec3 n;              // unit normal pointing from j (or the wall) to i
  double overlap;      // > 0
  double r_eff;        // R*
  double m_eff;        // m*
  double arm_i;        // distance from centre of i to the contact point
  double arm_j;        // same for j (0 for a wall)
  double area;         // contact area for cohesion [m^2]
  Vec3 v_rel;          // velocity of i's surface minus j's surface at the contact point
  Vec3 w_rel;          // w_i - w_j
};

struct ContactOutput {
  Vec3 force;     // on i (j receives -force)
  Vec3 torque_i;
  Vec3 torque_j;
  Vec3 rolling = Vec3::Zero();  // cdt torque on i (j receives -rolling), see rolling_static.h
  double rolling_capacity = 0.0;  // cdt: the most the contact resists rolling with [N m]
  static ContactOutput zero() {
    return {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), 0.0};
  }
};

__attribute__((always_inline)) inline ContactOutput contact_force(const ContactInput& c, const PairParams& p, double dt,
                                   ContactHistory& h) {
  const HertzCoefficients k = hertz_coefficients(c.overlap, c.r_eff, c.m_eff, p);
  const double vn = c.v_rel.dot(c.n);
  const double fn_elastic = k.kn * c.overlap;
  double fn = fn_elastic - k.gamma_n * vn;
  // The Coulomb limit takes |Fn| without the cohesion (LIGGGHTS' default), or with it under
  // `tangential_reduce` (see PairParams).
  double fn_limit = fn;
  if (p.cohesion > 0.0) {
    fn -= sjkr_force(p.cohesion, c.area);
    if (p.tangential_reduce) fn_limit = fn;
  }

  const Vec3 vt = c.v_rel - vn * c.n;
  const Vec3 ft = tangential_history_force(h.shear, vt, c.n, k.kt, k.gamma_t, p.friction,
                                           std::fabs(fn_limit), dt);
  ContactOutput out;
  out.force = fn * c.n + ft;
  const Vec3 nxft = c.n.cross(ft);
  out.torque_i = -c.arm_i * nxft;
  out.torque_j = -c.arm_j * nxft;

  if (p.rolling > 0.0) {
    // The full relative rotation, twist about the normal included (LIGGGHTS' rolling option
    // `torsionTorque on`): without it a resting sphere spinning about the contact normal
    // would spin forever and a packing never comes to rest.
    const Vec3& w_shear = c.w_rel;
    if (p.rolling_model == RollingModel::kCdt) {
      out.rolling_capacity = rolling_cdt_capacity(p.rolling, fn_elastic, c.r_eff);
      out.rolling = rolling_cdt_torque(w_shear, out.rolling_capacity);
    } else {
      const Vec3 tr = rolling_epsd2_torque(h.rolling, w_shear, k.kt, p.rolling, fn_elastic,
                                           c.r_eff, dt);
      out.torque_i += tr;
      out.torque_j -= tr;
    }
  }
  return out;
}

}  // namespace dem
