// A 6:1 polydisperse frictional packing with rolling friction (the elevator's radii 0.03,
// 0.015, 0.005 m by mass fractions 21/17/62 %) poured into a box settles to rest: kinetic
// energy below 1e-8 of its peak, no blow-up. The same run on 1 and 2 threads gives the same bits.
#include "check.h"

using dem::Vec3;

static dem::Simulation make(int threads) {
  dem::Simulation s(2e-5, Vec3(0, 0, -9.81), Vec3(0, 0, 0), Vec3(0.2, 0.2, 0.5), {false, false, false}, threads);
  const int t = s.add_material(check::material(0.4, 0.5, 0.1));
  for (int k = 0; k < 3; ++k) {
    Vec3 n = Vec3::Zero();
    n[k] = 1.0;
    s.add_plane(Vec3::Zero(), n, t);
    if (k < 2) s.add_plane(Vec3::Constant(0.2), -n, t);
  }
  dem::InsertRequest req;
  req.radii = {0.03, 0.015, 0.005};
  req.fractions = {0.21, 0.17, 0.62};
  req.total_mass = 0.6;
  req.type = t;
  req.seed = 11;
  s.insert_box(Vec3(0, 0, 0.05), Vec3(0.2, 0.2, 0.45), req);
  return s;
}

int main() {
  check::guard("packing", [] {
    dem::Simulation s = make(1);
    std::printf("particles %zu\n", s.particles().size());
    double peak = 0.0, ke = 0.0;
    for (int chunk = 0; chunk < 200; ++chunk) {
      s.step(1000);
      ke = s.variable("ke");
      peak = std::max(peak, ke);
      if (chunk > 20 && ke < 1e-9 * peak) break;
    }
    std::printf("settled at t = %.2f s, ke/peak = %.3g\n", s.time(), ke / peak);
    check::is_true("packing settles: ke < 1e-8 of its peak", ke < 1e-8 * peak);
  });
  check::guard("threads", [] {
    dem::Simulation a = make(1), b = make(2);
    a.step(5000);
    b.step(5000);
    const auto &pa = a.particles(), &pb = b.particles();
    bool same = pa.size() == pb.size();
    for (size_t i = 0; same && i < pa.size(); ++i)
      same = pa.id[i] == pb.id[i] && (pa.x.col(i).array() == pb.x.col(i).array()).all() &&
             (pa.v.col(i).array() == pb.v.col(i).array()).all();
    check::is_true("1 and 2 threads give bit-identical states after 5000 steps", same);
  });
  return check::done();
}
