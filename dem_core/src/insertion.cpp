// Insertion of particles by a particle size distribution into a box or a closed mesh, with
// no overlap with particles already there, with each other, or with walls.
//
// Fractions are mass fractions by default (LIGGGHTS' particledistribution/discrete), or number
// fractions. The counts per radius are rounded from the requested total; each particle is
// tried at uniform random positions (seeded, so the same request gives the same packing),
// largest first, until it fits or the attempts run out. A size class whose particles keep
// failing is given up (the region is full for that size), so an insertion asked for far more
// than fits ends in bounded time; the report says what was asked and what was placed.
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <unordered_map>

#include "checks.h"
#include "error.h"
#include "simulation.h"

namespace dem {

namespace {

double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

// Ray-parity test: is x inside the closed triangle mesh? Casts along a fixed skew direction.
bool inside_mesh(const Mesh& m, const Vec3& x) {
  const Vec3 dir = Vec3(0.5773, 0.5774, 0.5775).normalized();
  int crossings = 0;
  for (const auto& t : m.triangles) {
    const Vec3 a = m.vertices.col(t[0]), b = m.vertices.col(t[1]), c = m.vertices.col(t[2]);
    const Vec3 e1 = b - a, e2 = c - a;
    const Vec3 h = dir.cross(e2);
    const double det = e1.dot(h);
    if (std::fabs(det) < 1e-14) continue;
    const double inv = 1.0 / det;
    const Vec3 s = x - a;
    const double u = s.dot(h) * inv;
    if (u < 0.0 || u > 1.0) continue;
    const Vec3 q = s.cross(e1);
    const double v = dir.dot(q) * inv;
    if (v < 0.0 || u + v > 1.0) continue;
    if (e2.dot(q) * inv > 0.0) ++crossings;
  }
  return crossings % 2 == 1;
}

// Volume enclosed by a closed triangle mesh (divergence theorem; either orientation).
double enclosed_volume(const Mesh& m) {
  double six_v = 0.0;
  for (const auto& t : m.triangles)
    six_v += m.vertices.col(t[0]).dot(m.vertices.col(t[1]).cross(m.vertices.col(t[2])));
  return std::fabs(six_v) / 6.0;
}

struct HashGrid {
  double h;
  std::unordered_map<int64_t, std::vector<int>> cells;
  int64_t key(int i, int j, int k) const {
    return (static_cast<int64_t>(i) * 73856093) ^ (static_cast<int64_t>(j) * 19349663) ^ (static_cast<int64_t>(k) * 83492791);
  }
  // clamped before the conversion (a box a billion radii long is no int overflow)
  static int cell(double f) { return static_cast<int>(std::clamp(std::floor(f), -1e9, 1e9)); }
  std::array<int, 3> coords(const Vec3& x) const { return {cell(x[0] / h), cell(x[1] / h), cell(x[2] / h)}; }
};

}  // namespace

InsertReport Simulation::insert(const InsertRequest& req, const Vec3& lo, const Vec3& hi,
                                int inside) {
  materials_.check_type(req.type, "type");
  const size_t nr = req.radii.size();
  if (nr == 0 || req.fractions.size() != nr)
    throw argument_error("radii and fractions must be non-empty and of equal length, got " +
                         std::to_string(nr) + " and " + std::to_string(req.fractions.size()));
  double sum = 0.0;
  for (size_t k = 0; k < nr; ++k) {
    if (!(std::isfinite(req.radii[k]) && req.radii[k] > 0.0))
      throw argument_error("radii[" + std::to_string(k) + "] = " + std::to_string(req.radii[k]) + " is invalid: must be > 0 m");
    if (!(std::isfinite(req.fractions[k]) && req.fractions[k] >= 0.0))
      throw argument_error("fractions[" + std::to_string(k) + "] = " + std::to_string(req.fractions[k]) + " is invalid: must be >= 0");
    sum += req.fractions[k];
  }
  if (std::fabs(sum - 1.0) > 1e-6)
    throw argument_error("fractions sum to " + std::to_string(sum) + "; they must sum to 1");
  if (!(req.total_mass > 0.0) && req.total_count <= 0)
    throw argument_error("give a total_mass > 0 kg or a total_count > 0");
  if (req.total_mass > 0.0 && !std::isfinite(req.total_mass))
    throw argument_error("total_mass = " + std::to_string(req.total_mass) + " kg is invalid: must be a finite mass > 0 kg");
  if (!finite3(req.velocity)) throw argument_error("insertion velocity must be finite");

  const double rho = materials_.material(req.type).density;
  std::vector<double> pmass(nr);
  for (size_t k = 0; k < nr; ++k) pmass[k] = rho * 4.0 / 3.0 * kPi * std::pow(req.radii[k], 3);
  // Number fractions from mass fractions: n_k ~ w_k / m_k.
  std::vector<double> numfrac(nr);
  double nsum = 0.0;
  for (size_t k = 0; k < nr; ++k) {
    numfrac[k] = req.mass_fractions ? req.fractions[k] / pmass[k] : req.fractions[k];
    nsum += numfrac[k];
  }
  for (double& f : numfrac) f /= nsum;
  double mean_mass = 0.0;
  for (size_t k = 0; k < nr; ++k) mean_mass += numfrac[k] * pmass[k];
  const double total = req.total_mass > 0.0 ? req.total_mass / mean_mass : static_cast<double>(req.total_count);
  if (!(total <= 0x1.0p53)) {  // counts are exact integers up to 2^53; far beyond any region
    std::ostringstream s;
    s << "total_mass = " << req.total_mass << " kg asks for " << total
      << " particles (mean particle mass " << mean_mass << " kg); at most 2^53 can be asked for";
    throw argument_error(s.str());
  }
  std::vector<std::pair<double, int64_t>> classes;  // (radius, count), largest first
  for (size_t k = 0; k < nr; ++k) classes.emplace_back(req.radii[k], static_cast<int64_t>(std::llround(total * numfrac[k])));
  std::sort(classes.begin(), classes.end(), [](auto& a, auto& b) { return a.first > b.first; });
  InsertReport report;
  double mean_volume = 0.0;
  for (size_t k = 0; k < nr; ++k) mean_volume += numfrac[k] * pmass[k] / rho;
  const double region = inside >= 0 ? enclosed_volume(meshes_[inside]) : (hi - lo).prod();
  report.capacity = kPackingLimit * region / mean_volume;
  for (const auto& cls : classes) report.requested += cls.second;

  double rmax = 0.0;
  for (double r : req.radii) rmax = std::max(rmax, r);
  for (double r : p_.radius) rmax = std::max(rmax, r);
  HashGrid grid{2.0 * rmax, {}};
  std::vector<Vec3> xs;
  std::vector<double> rs;
  for (size_t i = 0; i < p_.size(); ++i) {
    xs.push_back(p_.x.col(i));
    rs.push_back(p_.radius[i]);
  }
  auto add_to_grid = [&](int idx) {
    const auto c = grid.coords(xs[idx]);
    grid.cells[grid.key(c[0], c[1], c[2])].push_back(idx);
  };
  for (int i = 0; i < static_cast<int>(xs.size()); ++i) add_to_grid(i);
  const size_t existing = xs.size();

  auto overlaps_walls = [&](const Vec3& x, double r) {
    for (const Mesh& m : meshes_) {
      if (m.is_plane) {
        if ((x - m.plane_point).dot(m.plane_normal) < r) return true;
        continue;
      }
      for (const auto& t : m.triangles) {
        const Vec3 a = m.vertices.col(t[0]), b = m.vertices.col(t[1]), c = m.vertices.col(t[2]);
        const Vec3 lo_t = a.cwiseMin(b).cwiseMin(c).array() - r, hi_t = a.cwiseMax(b).cwiseMax(c).array() + r;
        if ((x.array() < lo_t.array()).any() || (x.array() > hi_t.array()).any()) continue;
        if ((x - closest_point_on_triangle(x, a, b, c).point).squaredNorm() < r * r) return true;
      }
    }
    return false;
  };
  auto overlaps_particles = [&](const Vec3& x, double r) {
    const auto c = grid.coords(x);
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          auto it = grid.cells.find(grid.key(c[0] + di, c[1] + dj, c[2] + dk));
          if (it == grid.cells.end()) continue;
          for (int q : it->second) {
            const double s = r + rs[q];
            if (grid_ready_ ? grid_.separation(x, xs[q]).squaredNorm() < s * s : (x - xs[q]).squaredNorm() < s * s) return true;
          }
        }
    return false;
  };

  std::mt19937_64 gen(req.seed);
  for (const auto& cls : classes) {
    const double r = cls.first;
    int failures = 0;  // consecutive particles of this class that found no place
    for (int64_t n = 0; n < cls.second; ++n) {
      if (failures >= kMaxConsecutiveFailures) {
        report.stopped = true;
        break;
      }
      ++failures;
      for (int a = 0; a < kAttemptsPerParticle; ++a) {
        Vec3 x;
        for (int k = 0; k < 3; ++k) {
          const double span = hi[k] - lo[k] - 2.0 * r;
          x[k] = span > 0.0 ? lo[k] + r + span * uniform01(gen) : 0.5 * (lo[k] + hi[k]);
        }
        if (inside >= 0 && !inside_mesh(meshes_[inside], x)) continue;
        if (overlaps_particles(x, r) || overlaps_walls(x, r)) continue;
        xs.push_back(x);
        rs.push_back(r);
        add_to_grid(static_cast<int>(xs.size()) - 1);
        failures = 0;
        break;
      }
    }
  }
  const int64_t added = static_cast<int64_t>(xs.size() - existing);
  std::vector<double> flat(3 * added), radius(added), vel(3 * added);
  std::vector<int> types(added, req.type), tags(added, req.tag);
  for (int64_t k = 0; k < added; ++k) {
    for (int d = 0; d < 3; ++d) {
      flat[3 * k + d] = xs[existing + k][d];
      vel[3 * k + d] = req.velocity[d];
    }
    radius[k] = rs[existing + k];
  }
  add_particles(added, flat.data(), radius.data(), types.data(), vel.data(), nullptr, tags.data());
  report.inserted = added;
  for (int64_t k = 0; k < added; ++k) report.inserted_mass += rho * 4.0 / 3.0 * kPi * std::pow(radius[k], 3);
  return report;
}

InsertReport Simulation::insert_box(const Vec3& lo, const Vec3& hi, const InsertRequest& req) {
  if (!finite3(lo) || !finite3(hi) || !((hi - lo).array() > 0.0).all())
    throw argument_error("insertion box needs lo < hi on every axis, got " + vec_str(lo) + ", " + vec_str(hi));
  return insert(req, lo, hi, -1);
}

InsertReport Simulation::insert_mesh(int mesh, const InsertRequest& req) {
  check_mesh(mesh, "mesh");
  const Mesh& m = meshes_[mesh];
  if (m.is_plane) throw argument_error("mesh " + std::to_string(mesh) + " is a plane; insertion needs a closed triangle mesh");
  const Vec3 lo = m.vertices.rowwise().minCoeff(), hi = m.vertices.rowwise().maxCoeff();
  return insert(req, lo, hi, mesh);
}

}  // namespace dem
