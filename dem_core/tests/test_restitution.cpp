// Normal restitution: the measured coefficient equals the configured e (Hertz with LIGGGHTS'
// damping), sphere-sphere and sphere-mesh, for e = 0.2, 0.5, 0.9.
#include "check.h"

using dem::Vec3;

static double sphere_sphere(double e) {
  dem::Simulation s(1e-6, Vec3::Zero(), Vec3(-0.1, -0.1, -0.1), Vec3(0.1, 0.1, 0.1), {false, false, false}, 1);
  const int t = s.add_material(check::material(e, 0.0));
  check::add_one(s, Vec3(-0.006, 0, 0), 0.005, t, Vec3(0.5, 0, 0));
  check::add_one(s, Vec3(0.006, 0, 0), 0.005, t, Vec3(-0.5, 0, 0));
  s.step(20000);
  const auto& p = s.particles();
  double vrel = 0.0;
  for (size_t i = 0; i < 2; ++i) vrel += (p.x(0, i) < 0 ? -1.0 : 1.0) * p.v(0, i);
  return vrel / 1.0;
}

static double sphere_mesh(double e) {
  dem::Simulation s(1e-6, Vec3::Zero(), Vec3(-0.1, -0.1, -0.1), Vec3(0.1, 0.1, 0.1), {false, false, false}, 1);
  const int t = s.add_material(check::material(e, 0.0));
  check::add_plate(s, 0.003, -0.002, 0.0, 0.05, t);  // the sphere lands near the diagonal edge
  check::add_one(s, Vec3(0, 0, 0.0051), 0.005, t, Vec3(0, 0, -1.0));
  s.step(20000);
  return s.particles().v(2, 0) / 1.0;
}

int main() {
  for (double e : {0.2, 0.5, 0.9}) {
    char what[80];
    std::snprintf(what, sizeof what, "sphere-sphere restitution e=%.1f", e);
    check::near(what, sphere_sphere(e), e, 0.01);
    std::snprintf(what, sizeof what, "sphere-mesh restitution e=%.1f", e);
    check::near(what, sphere_mesh(e), e, 0.01);
  }
  return check::done();
}
