// Rolling resistance: with cdt (and epsd2) rolling friction mu_r, a sphere stays at rest on an
// incline with tan(theta) below mu_r and rolls above it; the threshold is found within 1 deg.
// Rolling torques are couples between the two spheres of a contact, equal and opposite: a free
// pair keeps its angular momentum, in cdt's static branch too.
#include "check.h"

using dem::Vec3;

// Distance a sphere covers in 0.5 s on an incline of angle theta (gravity tilted).
static double distance_on_incline(double theta_deg, double mu_r, dem::RollingModel model) {
  const double th = theta_deg * dem::kPi / 180.0;
  dem::Simulation s(1e-5, Vec3(9.81 * std::sin(th), 0, -9.81 * std::cos(th)), Vec3(-1, -1, -0.1), Vec3(3, 1, 1), {false, false, false}, 1);
  const int t = s.add_material(check::material(0.5, 1.0, mu_r, 700.0, 5e6, model));
  s.add_plane(Vec3::Zero(), Vec3::UnitZ(), t);
  check::add_one(s, Vec3(0, 0, 0.01 - 1.8e-5), 0.01, t);
  s.step(10000);
  const double x0 = s.particles().x(0, 0);
  s.step(50000);
  return s.particles().x(0, 0) - x0;
}

// Total angular momentum about the origin, sum of I w + m x cross v, of every particle.
static Vec3 angular_momentum(const dem::Simulation& s) {
  const dem::Particles& p = s.particles();
  Vec3 l = Vec3::Zero();
  for (size_t i = 0; i < p.size(); ++i)
    l += p.omega.col(i) / p.inv_inertia[i] + p.mass[i] * Vec3(p.x.col(i)).cross(Vec3(p.v.col(i)));
  return l;
}

// A free pair of unequal spheres (r 5 and 2.5 mm) held together by SJKR cohesion at their
// equilibrium overlap, no gravity, no sliding friction, mu_r = 0.3; the big one spins slowly
// about an axis across the contact normal. Only the rolling couple acts between them, so the
// pair's angular momentum stays what it was, and once their relative rotation has stopped
// they spin together at w0 I1 / (I1 + I2).
static void free_pair_keeps_angular_momentum(dem::RollingModel model, const char* name) {
  dem::Material m = check::material(0.5, 0.0, 0.3, 700.0, 5e6, model);
  m.cohesion = 1e5;
  const double r1 = 0.005, r2 = 0.0025, w0 = 0.002;
  const double overlap = check::cohesive_equilibrium_overlap(m, r1, r2);
  dem::Simulation s(1e-5, Vec3::Zero(), Vec3(-0.05, -0.05, -0.05), Vec3(0.05, 0.05, 0.05), {false, false, false}, 1);
  const int t = s.add_material(m);
  check::add_one(s, Vec3(-r1, 0, 0), r1, t, Vec3::Zero(), Vec3(0, 0, w0));
  check::add_one(s, Vec3(r2 - overlap, 0, 0), r2, t);
  s.step(1);
  const Vec3 l0 = Vec3(0, 0, w0 / s.particles().inv_inertia[0]);
  s.step(20000);  // 0.2 s
  char what[160];
  std::snprintf(what, sizeof what, "%s: free cohesive pair, |L - L0| / |L0| after 0.2 s", name);
  check::abs_near(what, (angular_momentum(s) - l0).norm() / l0.norm(), 0.0, 1e-9);
  if (model != dem::RollingModel::kCdt) return;  // epsd2 is a spring without damping: it rings
  const dem::Particles& p = s.particles();
  const double i1 = 1.0 / p.inv_inertia[0], i2 = 1.0 / p.inv_inertia[1];
  std::snprintf(what, sizeof what, "%s: the pair spins together at w0 I1 / (I1 + I2) [rad/s]", name);
  check::near(what, p.omega(2, 0), w0 * i1 / (i1 + i2), 1e-3);
  std::snprintf(what, sizeof what, "%s: ... and so does the small sphere [rad/s]", name);
  check::near(what, p.omega(2, 1), w0 * i1 / (i1 + i2), 1e-3);
}

int main() {
  free_pair_keeps_angular_momentum(dem::RollingModel::kCdt, "cdt");
  free_pair_keeps_angular_momentum(dem::RollingModel::kEpsd2, "epsd2");
  const double mu_r = 0.2, critical = std::atan(mu_r) * 180.0 / dem::kPi;  // 11.31 deg
  for (auto model : {dem::RollingModel::kCdt, dem::RollingModel::kEpsd2}) {
    const char* name = model == dem::RollingModel::kCdt ? "cdt" : "epsd2";
    check::guard(name, [&] {
      char what[120];
      const double below = distance_on_incline(critical - 1.0, mu_r, model);
      const double above = distance_on_incline(critical + 1.0, mu_r, model);
      std::snprintf(what, sizeof what, "%s: at rest 1 deg below atan(mu_r) (moved [m])", name);
      check::abs_near(what, below, 0.0, 1e-5);
      // Above: rolls from rest with a = 5/7 g (sin th - mu_r cos th), the torque balance of a
      // rigid sphere under a resisting moment mu_r Fn r; measured from 0.1 s to 0.6 s.
      const double th = (critical + 1.0) * dem::kPi / 180.0;
      const double a = 5.0 / 7.0 * 9.81 * (std::sin(th) - mu_r * std::cos(th));
      std::snprintf(what, sizeof what, "%s: rolls 1 deg above, distance from 0.1 to 0.6 s [m]", name);
      check::near(what, above, 0.5 * a * (0.36 - 0.01), 0.05);
    });
  }
  return check::done();
}
