// Sliding friction: a sphere launched without spin on a plane slides, then rolls at 5/7 of its
// launch speed (Coulomb friction and the history spring together), on a plane and on a mesh.
// A resting contact under a tangential load below mu Fn does not creep.
// An oblique impact on a plane gives the spin LIGGGHTS gives: the contact point, where friction
// acts, is halfway into the overlap (r - overlap / 2 from the centre), its default surface model.
#include "check.h"

using dem::Vec3;

// Overlap at which Hertz carries the weight of a sphere resting on a wall of the same material.
static double resting_overlap(const dem::Material& m, double r, double g) {
  const double mass = m.density * 4.0 / 3.0 * dem::kPi * r * r * r;
  const double y_eff = m.young / (2.0 * (1.0 - m.poisson * m.poisson));
  return std::pow(mass * g / (4.0 / 3.0 * y_eff * std::sqrt(r)), 2.0 / 3.0);
}

static double roll_speed(bool mesh) {
  dem::Simulation s(1e-5, Vec3(0, 0, -9.81), Vec3(-1, -1, -0.1), Vec3(2, 1, 1), {false, false, false}, 1);
  const dem::Material m = check::material(0.5, 0.3);
  const int t = s.add_material(m);
  if (mesh) check::add_plate(s, 0.5, 0.0, 0.0, 1.0, t);
  else s.add_plane(Vec3::Zero(), Vec3::UnitZ(), t);
  check::add_one(s, Vec3(0, 0, 0.01 - resting_overlap(m, 0.01, 9.81)), 0.01, t, Vec3(1.0, 0, 0));
  s.step(40000);  // 0.4 s; sliding ends after 2 v0 / (7 mu g) = 0.097 s
  return s.particles().v(0, 0);
}

// Displacement along the incline over `steps` steps after settling on it.
static double creep(double tan_theta, double mu, int steps) {
  // Gravity tilted instead of the plane: the same as an incline of angle theta.
  const double th = std::atan(tan_theta);
  dem::Simulation s(1e-5, Vec3(9.81 * std::sin(th), 0, -9.81 * std::cos(th)), Vec3(-1, -1, -0.1), Vec3(1, 1, 1), {false, false, false}, 1);
  dem::Material m = check::material(0.5, mu, 1.0);  // rolling blocked: only sliding is tested
  const int t = s.add_material(m);
  s.add_plane(Vec3::Zero(), Vec3::UnitZ(), t);
  check::add_one(s, Vec3(0, 0, 0.01 - resting_overlap(m, 0.01, 9.81 * std::cos(th))), 0.01, t);
  s.step(20000);
  const double x0 = s.particles().x(0, 0);
  s.step(steps);
  return s.particles().x(0, 0) - x0;
}

// A sphere (r 5 mm, E 5 MPa, nu 0.3, rho 700 kg/m^3, e 0.9, mu 0.5) without spin hits the
// plane z = 0 at 1 m/s, 25 deg from the normal, no gravity, dt 1e-6 s; after 0.01 s
// LIGGGHTS-PUBLIC 3.8.0 (tools/liggghts/wall_impact.in, `python tools/compare_liggghts.py
// --cases wall_impact`) gives w_y = 27.8225258144518 rad/s, v = (0.365997803947094, 0,
// 0.815659486125989) m/s. With the contact point at r - overlap it would be 33.29 rad/s.
static void oblique_impact() {
  dem::Simulation s(1e-6, Vec3::Zero(), Vec3(-0.05, -0.05, -0.01), Vec3(0.05, 0.05, 0.05), {false, false, false}, 1);
  s.set_skin(0.0025);
  const int t = s.add_material(check::material(0.9, 0.5));
  s.add_plane(Vec3::Zero(), Vec3::UnitZ(), t);
  const double a = 25.0 * dem::kPi / 180.0;
  check::add_one(s, Vec3(0, 0, 0.0055), 0.005, t, Vec3(std::sin(a), 0, -std::cos(a)));
  s.step(10000);
  const dem::Particles& p = s.particles();
  check::near("oblique impact: spin after, as LIGGGHTS [rad/s]", p.omega(1, 0), 27.8225258144518, 1e-6);
  check::near("oblique impact: tangential velocity after, as LIGGGHTS [m/s]", p.v(0, 0), 0.365997803947094, 1e-6);
  check::near("oblique impact: normal velocity after, as LIGGGHTS [m/s]", p.v(2, 0), 0.815659486125989, 1e-6);
}

int main() {
  oblique_impact();
  check::near("sliding sphere on a plane rolls at 5/7 v0", roll_speed(false), 5.0 / 7.0, 0.02);
  check::near("sliding sphere on a mesh rolls at 5/7 v0", roll_speed(true), 5.0 / 7.0, 0.02);
  check::abs_near("no creep under tangential load 0.6 mu Fn over 1 s [m]", creep(0.3, 0.5, 100000), 0.0, 1e-6);
  // Above mu the sphere slides from rest (rolling is blocked) with a = g (sin th - mu cos th):
  // from t = 0.2 s (end of settling) to 0.7 s it covers a/2 (0.7^2 - 0.2^2).
  const double th = std::atan(0.7), a = 9.81 * (std::sin(th) - 0.5 * std::cos(th));
  check::near("sliding distance on an incline steeper than mu, 0.2..0.7 s", creep(0.7, 0.5, 50000), 0.5 * a * (0.49 - 0.04), 0.02);
  return check::done();
}
