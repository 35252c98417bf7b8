// Rolling resistance: with cdt (and epsd2) rolling friction mu_r, a sphere stays at rest on an
// incline with tan(theta) below mu_r and rolls above it; the threshold is found within 1 deg.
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

int main() {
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
