// Free flight: a sphere falls exactly as z0 + v0 t - g t^2 / 2 (velocity Verlet is exact for a
// constant force); with air drag it reaches the terminal velocity of the drag law.
#include "air_drag.h"
#include "check.h"

using dem::Vec3;

// Terminal speed: m g = |F_drag(v)|, solved by bisection on the same drag law.
static double terminal_speed(const dem::Air& air, double r, double mass, double g) {
  double lo = 0.0, hi = 1000.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (dem::drag_force(air, Vec3(0, 0, -mid), r).norm() < mass * g) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

static void drag_case(const char* what, double density, double r, double seconds, double dt) {
  dem::Simulation s(dt, Vec3(0, 0, -9.81), Vec3(0, 0, -100), Vec3(0.1, 0.1, 1), {false, false, false}, 1);
  const int t = s.add_material(check::material(0.5, 0.5, 0.0, density));
  dem::Air air;
  air.enabled = true;
  s.set_air(air);
  check::add_one(s, Vec3(0.05, 0.05, 0.5), r, t);
  s.step(static_cast<int64_t>(seconds / dt));
  const double mass = density * 4.0 / 3.0 * dem::kPi * r * r * r;
  const double vt = terminal_speed(air, r, mass, 9.81);
  const double re = air.density * vt * 2 * r / air.viscosity;
  char label[120];
  std::snprintf(label, sizeof label, "%s terminal velocity (Re = %.0f)", what, re);
  check::near(label, -s.particles().v(2, 0), vt, 0.01);
}

int main() {
  {
    const double dt = 5e-5;
    dem::Simulation s(dt, Vec3(0, 0, -9.81), Vec3(0, 0, -10), Vec3(1, 1, 10), {false, false, false}, 1);
    const int t = s.add_material(check::material(0.5, 0.5, 0.0, 700.0, 5e8));
    check::add_one(s, Vec3(0.5, 0.5, 5.0), 0.05, t, Vec3(0.3, 0.0, 2.0));
    s.step(20000);
    const double T = 20000 * dt;
    check::near("free fall height after 1 s", s.particles().x(2, 0), 5.0 + 2.0 * T - 0.5 * 9.81 * T * T, 1e-9);
    check::near("free flight horizontal position after 1 s", s.particles().x(0, 0), 0.5 + 0.3 * T, 1e-9);
    check::near("free fall velocity after 1 s", s.particles().v(2, 0), 2.0 - 9.81 * T, 1e-9);
  }
  drag_case("paper-like chip (rho 50, r 5 mm)", 50.0, 0.005, 4.0, 2e-5);
  drag_case("light flake (rho 5, r 5 mm)", 5.0, 0.005, 3.0, 5e-6);
  return check::done();
}
