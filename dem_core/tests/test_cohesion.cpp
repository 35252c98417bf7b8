// SJKR cohesion and friction: the Coulomb limit of the tangential force is mu |Fn| with Fn
// the Hertz force and its damping, the cohesion left out (LIGGGHTS' default); with
// `tangential_reduce` it is mu |Fn - k_c A|, which is zero at the cohesive equilibrium.
//
// Case (also `python tools/compare_liggghts.py --cases spin_down`): two equal spheres, r 5 mm,
// E 5 MPa, nu 0.3, rho 700 kg/m^3, e 0.5, mu 0.5, k_c 1e5 J/m^3, at their equilibrium overlap,
// no gravity, dt 1e-6 s; sphere 1 spins at 2 rad/s about y, across the contact normal (x), so
// the contact slides. Its spin after 0.02 s, LIGGGHTS-PUBLIC 3.8.0 (Debian's `liggghts`,
// tools/liggghts/spin_down.in, the pair read from a data file):
//   tangential_reduce off: 1.28871503464885 rad/s
//   tangential_reduce on:  1.9984261694525 rad/s; with no friction at all it would keep its
//   2 rad/s, which is the answer checked here (the net normal force is zero to rounding).
#include "check.h"

using dem::Vec3;

static double spin_after(bool tangential_reduce) {
  dem::Material m = check::material(0.5, 0.5);
  m.cohesion = 1e5;
  const double r = 0.005;
  const double overlap = check::cohesive_equilibrium_overlap(m, r, r);
  dem::Simulation s(1e-6, Vec3::Zero(), Vec3(-0.05, -0.05, -0.05), Vec3(0.05, 0.05, 0.05), {false, false, false}, 1);
  s.set_skin(0.5 * r);
  s.set_tangential_reduce(tangential_reduce);
  const int t = s.add_material(m);
  check::add_one(s, Vec3(-(r - 0.5 * overlap), 0, 0), r, t, Vec3::Zero(), Vec3(0, 2.0, 0));
  check::add_one(s, Vec3(r - 0.5 * overlap, 0, 0), r, t);
  s.step(20000);
  const dem::Particles& p = s.particles();
  return p.id[0] == 1 ? p.omega(1, 0) : p.omega(1, 1);
}

int main() {
  check::guard("spin-down", [] {
    check::near("cohesive pair spins down as LIGGGHTS' default (reduce off) [rad/s]",
                spin_after(false), 1.28871503464885, 1e-6);
    check::near("tangential_reduce on: no friction at the equilibrium [rad/s]", spin_after(true),
                2.0, 1e-6);
  });
  return check::done();
}
