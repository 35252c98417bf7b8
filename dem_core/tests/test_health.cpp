// Degenerate and failing states: two spheres with coincident centres are pushed apart along a
// fixed axis (the higher id towards +x) instead of being skipped for want of a normal, and a
// step whose last half kick takes a particle above max_speed reports the blow-up at once.
#include "check.h"
#include "error.h"

using dem::Vec3;

static void coincident_centres_separate() {
  dem::Simulation s(1e-6, Vec3::Zero(), Vec3(-0.2, -0.2, -0.2), Vec3(0.2, 0.2, 0.2), {false, false, false}, 1);
  const int t = s.add_material(check::material(0.5, 0.5));
  check::add_one(s, Vec3::Zero(), 0.005, t);
  check::add_one(s, Vec3::Zero(), 0.005, t);
  s.step(2000);
  const dem::Particles& p = s.particles();
  const int hi = p.id[0] > p.id[1] ? 0 : 1, lo = 1 - hi;
  const Vec3 d = p.x.col(hi) - p.x.col(lo);
  check::is_true("coincident centres: apart after 2 ms (distance > r1 + r2)", d.norm() > 0.01);
  check::is_true("... along x, the higher id towards +x", d.x() > 0.0 && d.y() == 0.0 && d.z() == 0.0);
  check::abs_near("... momentum stays zero [kg m/s]", (p.mass[0] * p.v.col(0) + p.mass[1] * p.v.col(1)).norm(), 0.0, 1e-15);
}

// A free particle under g = 9.81 m/s^2 with dt = 1e-5 s, starting 7.5e-5 m/s below
// max_speed = 1 m/s: the drift scan of step 1 sees 1 - 2.6e-5 m/s (after the first half kick),
// the step ends at 1 + 2.3e-5 m/s.
static void speed_above_limit_fails_the_step_that_reached_it() {
  dem::Simulation s(1e-5, Vec3(0, 0, -9.81), Vec3(-1, -1, -1), Vec3(1, 1, 1), {false, false, false}, 1);
  s.set_limits(0.3, 1.0, 2.0);
  const int t = s.add_material(check::material(0.5, 0.5));
  check::add_one(s, Vec3::Zero(), 0.005, t, Vec3(0, 0, -(1.0 - 7.5e-5)));
  int code = 0;
  try {
    s.step(1);
  } catch (const dem::Error& e) {
    code = e.code();
    std::printf("     step(1) raised: %s\n", e.what());
  }
  check::is_true("step(1) raises DEM_ERR_BLOWUP when its last half kick passes max_speed", code == DEM_ERR_BLOWUP);
}

int main() {
  check::guard("coincident", coincident_centres_separate);
  check::guard("max_speed", speed_above_limit_fails_the_step_that_reached_it);
  return check::done();
}
