// A minimal check harness for the ctest executables: each test prints what it measured
// against what physics says, and the executable exits non-zero if any check failed.
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "simulation.h"

namespace check {

inline int& failures() {
  static int n = 0;
  return n;
}

inline void near(const char* what, double measured, double expected, double tol_rel) {
  const double err = std::fabs(measured - expected) / std::max(std::fabs(expected), 1e-300);
  const bool ok = err <= tol_rel;
  std::printf("%s %-60s measured %.8g expected %.8g (rel err %.3g, tol %.3g)\n",
              ok ? "PASS" : "FAIL", what, measured, expected, err, tol_rel);
  if (!ok) ++failures();
}

inline void abs_near(const char* what, double measured, double expected, double tol) {
  const bool ok = std::fabs(measured - expected) <= tol;
  std::printf("%s %-60s measured %.8g expected %.8g (tol %.3g)\n", ok ? "PASS" : "FAIL", what,
              measured, expected, tol);
  if (!ok) ++failures();
}

inline void is_true(const char* what, bool ok) {
  std::printf("%s %s\n", ok ? "PASS" : "FAIL", what);
  if (!ok) ++failures();
}

// Runs a test body; an exception from the engine is a failure, not a crash.
inline void guard(const char* what, const std::function<void()>& body) {
  try {
    body();
  } catch (const std::exception& e) {
    std::printf("FAIL %s raised: %s\n", what, e.what());
    ++failures();
  }
}

inline int done() {
  std::printf("%d failure(s)\n", failures());
  return failures() == 0 ? 0 : 1;
}

inline dem::Material material(double e, double mu, double mur = 0.0, double density = 700.0,
                              double young = 5e6, dem::RollingModel rm = dem::RollingModel::kCdt) {
  dem::Material m;
  m.young = young;
  m.poisson = 0.3;
  m.density = density;
  m.restitution = e;
  m.friction = mu;
  m.rolling_friction = mur;
  m.rolling_model = rm;
  return m;
}

inline void add_one(dem::Simulation& s, const dem::Vec3& x, double r, int type,
                    const dem::Vec3& v = dem::Vec3::Zero(), const dem::Vec3& w = dem::Vec3::Zero(),
                    int tag = 0) {
  s.add_particles(1, x.data(), &r, &type, v.data(), w.data(), &tag);
}

// A square plate of two triangles in the plane z = z0, centred at (cx, cy), half-size h.
inline int add_plate(dem::Simulation& s, double cx, double cy, double z0, double h, int type) {
  const double v[12] = {cx - h, cy - h, z0, cx + h, cy - h, z0, cx + h, cy + h, z0, cx - h, cy + h, z0};
  const int t[6] = {0, 1, 2, 0, 2, 3};
  return s.add_mesh(4, v, 2, t, type);
}

// Overlap at which the Hertz force of two spheres of material m (radii r1, r2) equals their
// SJKR cohesion k_c A: the resting state of a free cohesive pair (bisection; the net normal
// force is attractive below it and repulsive above it).
inline double cohesive_equilibrium_overlap(const dem::Material& m, double r1, double r2) {
  dem::MaterialTable table;
  table.add(m);
  const double y_eff = table.pair(0, 0).y_eff, r_eff = r1 * r2 / (r1 + r2);
  auto net = [&](double overlap) {
    const double hertz = 4.0 / 3.0 * y_eff * std::sqrt(r_eff * overlap) * overlap;
    return hertz - m.cohesion * dem::contact_area_spheres(r1 + r2 - overlap, r1, r2);
  };
  double lo = 1e-15, hi = 0.5 * std::min(r1, r2);
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (net(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace check
