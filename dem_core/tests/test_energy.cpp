// Energy: elastic (e = 1), frictionless spheres in a box of planes conserve kinetic plus Hertz
// elastic energy, E_el = 8/15 Y* sqrt(R*) overlap^(5/2) per contact, over 1e5 steps.
#include <random>

#include "check.h"

using dem::Vec3;

static double total_energy(const dem::Simulation& s, double y_eff_pair, double y_eff_wall, double box) {
  const dem::Particles& p = s.particles();
  double e = s.variable("ke");
  const double c = 8.0 / 15.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const double ri = p.radius[i];
    for (int k = 0; k < 3; ++k) {
      for (double d : {p.x(k, i), box - p.x(k, i)})
        if (d < ri) e += c * y_eff_wall * std::sqrt(ri) * std::pow(ri - d, 2.5);
    }
    for (size_t j = i + 1; j < p.size(); ++j) {
      const double rj = p.radius[j];
      const double dist = (p.x.col(i) - p.x.col(j)).norm();
      if (dist < ri + rj) e += c * y_eff_pair * std::sqrt(ri * rj / (ri + rj)) * std::pow(ri + rj - dist, 2.5);
    }
  }
  return e;
}

int main() {
  check::guard("energy", [] {
    const double box = 0.1;
    dem::Simulation s(1e-5, Vec3::Zero(), Vec3::Constant(-0.01), Vec3::Constant(box + 0.01), {false, false, false}, 1);
    const dem::Material m = check::material(1.0, 0.0);
    const int t = s.add_material(m);
    for (int k = 0; k < 3; ++k) {
      Vec3 n = Vec3::Zero();
      n[k] = 1.0;
      s.add_plane(Vec3::Zero(), n, t);
      s.add_plane(Vec3::Constant(box), -n, t);
    }
    dem::InsertRequest req;
    req.radii = {0.005, 0.0035};
    req.fractions = {0.5, 0.5};
    req.mass_fractions = false;
    req.total_count = 200;
    req.type = t;
    req.seed = 3;
    s.insert_box(Vec3::Zero(), Vec3::Constant(box), req);
    std::mt19937_64 g(7);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    const int64_t n = static_cast<int64_t>(s.particles().size());
    std::vector<double> v(3 * n);
    for (double& c : v) c = u(g);
    // Same particles again with random velocities.
    dem::Simulation s2(1e-5, Vec3::Zero(), Vec3::Constant(-0.01), Vec3::Constant(box + 0.01), {false, false, false}, 1);
    const int t2 = s2.add_material(m);
    for (int k = 0; k < 3; ++k) {
      Vec3 nn = Vec3::Zero();
      nn[k] = 1.0;
      s2.add_plane(Vec3::Zero(), nn, t2);
      s2.add_plane(Vec3::Constant(box), -nn, t2);
    }
    const dem::Particles& p = s.particles();
    std::vector<int> types(n, t2);
    s2.add_particles(n, p.x.data(), p.radius.data(), types.data(), v.data(), nullptr, nullptr);
    const double y_eff = m.young / (2.0 * (1.0 - m.poisson * m.poisson));
    const double e0 = total_energy(s2, y_eff, y_eff, box);
    double worst = 0.0;
    for (int chunk = 0; chunk < 100; ++chunk) {
      s2.step(1000);
      worst = std::max(worst, std::fabs(total_energy(s2, y_eff, y_eff, box) - e0) / e0);
    }
    std::printf("particles %lld, steps %.0f, neighbour builds %.0f\n", static_cast<long long>(n), s2.variable("steps"), s2.variable("neighbor_builds"));
    check::abs_near("largest relative energy error over 1e5 steps", worst, 0.0, 0.005);
  });
  return check::done();
}
