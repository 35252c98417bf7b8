#include "simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "checks.h"
#include "error.h"
#include "rolling_static.h"
#include "timestep.h"

namespace dem {

namespace {

int64_t pair_key(int64_t a, int64_t b) {
  if (a > b) std::swap(a, b);
  return (a << 32) | b;
}

}  // namespace

Simulation::Simulation(double dt, const Vec3& gravity, const Vec3& lo, const Vec3& hi,
                       const std::array<bool, 3>& periodic, int threads)
    : dt_(dt), gravity_(gravity), lo_(lo), hi_(hi), periodic_(periodic), threads_(1) {
  if (!(std::isfinite(dt) && dt > 0.0))
    throw argument_error("dt = " + std::to_string(dt) + " is invalid: must be a finite time step > 0 s");
  if (!finite3(gravity)) throw argument_error("gravity must be three finite numbers, got " + vec_str(gravity));
  if (!finite3(lo) || !finite3(hi) || !((hi - lo).array() > 0.0).all())
    throw argument_error("domain must satisfy lo < hi on every axis, got lo = " + vec_str(lo) + ", hi = " + vec_str(hi));
  set_threads(threads);
}

void Simulation::set_threads(int threads) {
  if (threads < 1 || threads > 1024)
    throw argument_error("threads = " + std::to_string(threads) + " is invalid: must be in 1..1024");
  threads_ = threads;
}

void Simulation::set_skin(double skin) {
  if (!(std::isfinite(skin) && skin > 0.0))
    throw argument_error("skin = " + std::to_string(skin) + " is invalid: must be > 0 m");
  skin_ = skin;
  grid_ready_ = false;
  need_rebuild_ = true;
}

void Simulation::set_limits(double max_dt_fraction, double max_speed, double hertz_velocity) {
  if (!(max_dt_fraction > 0.0 && max_dt_fraction <= 1.0))
    throw argument_error("max_dt_fraction = " + std::to_string(max_dt_fraction) + " is invalid: must be in (0, 1]");
  if (!(max_speed > 0.0 && std::isfinite(max_speed)))
    throw argument_error("max_speed = " + std::to_string(max_speed) + " is invalid: must be > 0 m/s");
  if (!(hertz_velocity > 0.0 && std::isfinite(hertz_velocity)))
    throw argument_error("hertz_velocity = " + std::to_string(hertz_velocity) + " is invalid: must be > 0 m/s");
  max_dt_fraction_ = max_dt_fraction;
  max_speed_ = max_speed;
  hertz_velocity_ = hertz_velocity;
}

void Simulation::set_air(const Air& air) {
  if (air.enabled) {
    if (!(air.density > 0.0 && std::isfinite(air.density)))
      throw argument_error("air density = " + std::to_string(air.density) + " is invalid: must be > 0 kg/m^3");
    if (!(air.viscosity > 0.0 && std::isfinite(air.viscosity)))
      throw argument_error("air viscosity = " + std::to_string(air.viscosity) + " is invalid: must be > 0 Pa s");
    if (!finite3(air.velocity)) throw argument_error("air velocity must be finite, got " + vec_str(air.velocity));
  }
  air_ = air;
}

// ---------------------------------------------------------------------------------------
// particles

std::vector<int64_t> Simulation::add_particles(int64_t n, const double* x, const double* radius,
                                               const int* type, const double* v,
                                               const double* omega, const int* tag) {
  if (n < 0) throw argument_error("n = " + std::to_string(n) + " is invalid: must be >= 0");
  if (n > 0 && (!x || !radius || !type)) throw argument_error("x, radius and type are required");
  // Validate everything before changing anything.
  for (int64_t k = 0; k < n; ++k) {
    const Vec3 xi(x[3 * k], x[3 * k + 1], x[3 * k + 2]);
    if (!finite3(xi)) throw argument_error("x[" + std::to_string(k) + "] is not finite: " + vec_str(xi));
    for (int d = 0; d < 3; ++d)
      if (!periodic_[d] && (xi[d] < lo_[d] || xi[d] > hi_[d]))
        throw argument_error("x[" + std::to_string(k) + "] = " + vec_str(xi) + " is outside the domain " + vec_str(lo_) + ".." + vec_str(hi_));
    if (!(std::isfinite(radius[k]) && radius[k] > 0.0))
      throw argument_error("radius[" + std::to_string(k) + "] = " + std::to_string(radius[k]) + " is invalid: must be > 0 m");
    materials_.check_type(type[k], ("type[" + std::to_string(k) + "]").c_str());
    if (v && !finite3(Vec3(v[3 * k], v[3 * k + 1], v[3 * k + 2])))
      throw argument_error("v[" + std::to_string(k) + "] is not finite");
    if (omega && !finite3(Vec3(omega[3 * k], omega[3 * k + 1], omega[3 * k + 2])))
      throw argument_error("omega[" + std::to_string(k) + "] is not finite");
  }
  std::vector<int64_t> ids(n);
  const size_t first = p_.size();
  p_.resize(first + n);
  for (int64_t k = 0; k < n; ++k) {
    const Vec3 xi(x[3 * k], x[3 * k + 1], x[3 * k + 2]);
    const Vec3 vi = v ? Vec3(v[3 * k], v[3 * k + 1], v[3 * k + 2]) : Vec3::Zero();
    const Vec3 wi = omega ? Vec3(omega[3 * k], omega[3 * k + 1], omega[3 * k + 2]) : Vec3::Zero();
    ids[k] = next_id_++;
    p_.set(first + k, xi, vi, wi, radius[k], materials_.material(type[k]).density, type[k], tag ? tag[k] : 0, ids[k]);
  }
  wall_slots_.resize(p_.size() * kWallSlots);
  wall_in_use_.resize(p_.size(), 0);
  if (n > 0) need_rebuild_ = true;
  return ids;
}

// ---------------------------------------------------------------------------------------
// walls

void Simulation::check_mesh(int m, const char* what) const {
  if (m < 0 || m >= static_cast<int>(meshes_.size()))
    throw argument_error(std::string(what) + " = " + std::to_string(m) + " is not a mesh: " +
                         std::to_string(meshes_.size()) + " walls are defined");
}

const Mesh& Simulation::mesh(int m) const {
  check_mesh(m, "mesh");
  return meshes_[m];
}

int Simulation::add_mesh(int64_t nv, const double* vertices, int64_t nt, const int* triangles, int type) {
  materials_.check_type(type, "type");
  if (nv < 3) throw argument_error("n_vertices = " + std::to_string(nv) + " is invalid: a mesh needs at least 3 vertices");
  if (nt < 1) throw argument_error("n_triangles = " + std::to_string(nt) + " is invalid: a mesh needs at least 1 triangle");
  if (!vertices || !triangles) throw argument_error("vertices and triangles are required");
  Mesh m;
  m.type = type;
  m.vertices.resize(3, nv);
  for (int64_t k = 0; k < nv; ++k) {
    const Vec3 x(vertices[3 * k], vertices[3 * k + 1], vertices[3 * k + 2]);
    if (!finite3(x)) throw argument_error("vertices[" + std::to_string(k) + "] is not finite");
    m.vertices.col(k) = x;
  }
  for (int64_t k = 0; k < nt; ++k) {
    std::array<int, 3> t{triangles[3 * k], triangles[3 * k + 1], triangles[3 * k + 2]};
    for (int c = 0; c < 3; ++c)
      if (t[c] < 0 || t[c] >= nv)
        throw argument_error("triangles[" + std::to_string(k) + "] refers to vertex " + std::to_string(t[c]) + "; allowed 0.." + std::to_string(nv - 1));
    const Vec3 a = m.vertices.col(t[0]), b = m.vertices.col(t[1]), c = m.vertices.col(t[2]);
    if ((b - a).cross(c - a).norm() <= 1e-14 * std::max(1e-30, (b - a).squaredNorm()))
      throw argument_error("triangles[" + std::to_string(k) + "] is degenerate (zero area)");
    m.triangles.push_back(t);
  }
  m.reference = m.vertices;
  meshes_.push_back(std::move(m));
  statics_dirty_ = true;
  need_rebuild_ = true;
  return static_cast<int>(meshes_.size()) - 1;
}

int Simulation::add_plane(const Vec3& point, const Vec3& normal, int type) {
  materials_.check_type(type, "type");
  if (!finite3(point) || !finite3(normal) || normal.norm() == 0.0)
    throw argument_error("plane needs a finite point and a non-zero normal, got " + vec_str(point) + ", " + vec_str(normal));
  Mesh m;
  m.type = type;
  m.is_plane = true;
  m.plane_point = point;
  m.plane_normal = normal.normalized();
  meshes_.push_back(std::move(m));
  planes_.push_back(static_cast<int>(meshes_.size()) - 1);
  return static_cast<int>(meshes_.size()) - 1;
}

void Simulation::set_motion(int mesh, const Motion& motion) {
  check_mesh(mesh, "mesh");
  Mesh& m = meshes_[mesh];
  if (m.is_plane && motion.kind != MotionKind::kStatic)
    throw argument_error("mesh " + std::to_string(mesh) + " is a plane; planes cannot move (use a triangle mesh)");
  Motion mo = motion;
  if (mo.kind == MotionKind::kRotation) {
    if (!finite3(mo.axis) || mo.axis.norm() == 0.0) throw argument_error("rotation axis must be a non-zero vector");
    if (!finite3(mo.origin) || !std::isfinite(mo.omega)) throw argument_error("rotation origin and omega must be finite");
    mo.axis.normalize();
  }
  if (mo.kind == MotionKind::kTranslation && !finite3(mo.velocity))
    throw argument_error("translation velocity must be finite, got " + vec_str(mo.velocity));
  const bool was_moving = m.moving();
  m.rebase(time_);
  mo.t0 = time_;
  if (mo.kind == MotionKind::kBelt) mo.belt_d0 = belts_[mo.belt].displacement;
  m.motion = mo;
  m.update(time_, belts_);
  if (was_moving != m.moving()) statics_dirty_ = true;
  need_rebuild_ = true;
}

int Simulation::add_belt(const BeltPath& path, double speed, double acceleration) {
  if (!std::isfinite(speed)) throw argument_error("belt speed must be finite");
  if (!(std::isfinite(acceleration) && acceleration > 0.0))
    throw argument_error("belt acceleration = " + std::to_string(acceleration) + " is invalid: must be > 0 m/s^2");
  Belt b{path, 0.0, speed, speed, acceleration};
  belts_.push_back(b);
  return static_cast<int>(belts_.size()) - 1;
}

const Belt& Simulation::belt(int b) const {
  if (b < 0 || b >= static_cast<int>(belts_.size()))
    throw argument_error("belt = " + std::to_string(b) + " is not a belt: " + std::to_string(belts_.size()) + " are defined");
  return belts_[b];
}

void Simulation::attach_to_belt(int mesh, int b, double s0) {
  belt(b);
  if (!std::isfinite(s0)) throw argument_error("s0 must be finite");
  Motion mo;
  mo.kind = MotionKind::kBelt;
  mo.belt = b;
  mo.s0 = s0;
  set_motion(mesh, mo);
}

void Simulation::set_belt_speed(int b, double target) {
  belt(b);
  if (!std::isfinite(target)) throw argument_error("target_speed must be finite");
  belts_[b].target_speed = target;
}

int Simulation::add_sink(const Vec3& lo, const Vec3& hi) {
  if (!finite3(lo) || !finite3(hi) || !((hi - lo).array() > 0.0).all())
    throw argument_error("sink needs lo < hi on every axis, got " + vec_str(lo) + ", " + vec_str(hi));
  sinks_.push_back(Sink{lo, hi, {}, 0});
  return static_cast<int>(sinks_.size()) - 1;
}

const Sink& Simulation::sink(int s) const {
  if (s < 0 || s >= static_cast<int>(sinks_.size()))
    throw argument_error("sink = " + std::to_string(s) + " is not a sink: " + std::to_string(sinks_.size()) + " are defined");
  return sinks_[s];
}

// ---------------------------------------------------------------------------------------
// time step

void Simulation::timestep_limits(double* rayleigh, double* hertz) const {
  double tr = INFINITY, th = INFINITY;
  std::vector<double> rmin(materials_.size(), INFINITY);
  for (size_t i = 0; i < p_.size(); ++i) rmin[p_.type[i]] = std::min(rmin[p_.type[i]], p_.radius[i]);
  for (int t = 0; t < materials_.size(); ++t) {
    if (!std::isfinite(rmin[t])) continue;
    tr = std::min(tr, rayleigh_time(materials_.material(t), rmin[t]));
    th = std::min(th, hertz_time(materials_.material(t), rmin[t], hertz_velocity_));
  }
  *rayleigh = tr;
  *hertz = th;
}

void Simulation::check_timestep() const {
  double tr, th;
  timestep_limits(&tr, &th);
  const double limit = max_dt_fraction_ * std::min(tr, th);
  if (dt_ > limit) {
    std::ostringstream s;
    s << "dt = " << dt_ << " s is too large: it must be at most " << max_dt_fraction_
      << " x min(Rayleigh time " << tr << " s, Hertz time " << th << " s) = " << limit
      << " s for the smallest particle of each material";
    throw argument_error(s.str());
  }
}

// ---------------------------------------------------------------------------------------
// neighbour lists

void Simulation::setup_grid() {
  double rmin = INFINITY, rmax = 0.0;
  for (double r : p_.radius) {
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  if (p_.size() == 0) rmin = rmax = 0.01 * (hi_ - lo_).minCoeff();
  if (skin_ <= 0.0) skin_ = 0.5 * rmin;
  grid_.setup(lo_, hi_, periodic_, 2.0 * rmin + skin_);
  cells_.resize(grid_.count());
  static_bins_.resize(grid_.count());
  for (int k = 0; k < 3; ++k) {
    if (periodic_[k] && hi_[k] - lo_[k] < 2.0 * (2.0 * rmax + skin_)) {
      std::ostringstream s;
      s << "periodic axis " << k << " has length " << hi_[k] - lo_[k]
        << " m, shorter than twice the largest contact reach 2 (2 r_max + skin) = "
        << 2.0 * (2.0 * rmax + skin_) << " m";
      throw argument_error(s.str());
    }
  }
  grid_rmin_ = rmin;
  grid_rmax_ = rmax;
  grid_ready_ = true;
  statics_dirty_ = true;
}

void Simulation::rebuild() {
  // Grid sized for the radii present; rebuilt when new particles change them.
  double rmin = INFINITY, rmax = 0.0;
  for (double r : p_.radius) {
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  if (!grid_ready_ || (p_.size() > 0 && (rmin < grid_rmin_ || rmax > grid_rmax_))) setup_grid();

  // Wrap periodic coordinates into the box.
  for (size_t i = 0; i < p_.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (periodic_[k]) {
        const double L = hi_[k] - lo_[k];
        double& xk = p_.x(k, i);
        xk -= L * std::floor((xk - lo_[k]) / L);
      }

  // Old pair history keyed by particle ids, so it survives sorting and removals.
  std::vector<int64_t> old_keys(pair_i_.size());
  for (size_t k = 0; k < pair_i_.size(); ++k) old_keys[k] = pair_key(p_.id[pair_i_[k]], p_.id[pair_j_[k]]);
  std::vector<int> by_key(old_keys.size());
  std::iota(by_key.begin(), by_key.end(), 0);
  std::sort(by_key.begin(), by_key.end(), [&](int a, int b) { return old_keys[a] < old_keys[b]; });
  std::vector<int64_t> sorted_keys(old_keys.size());
  std::vector<ContactHistory> sorted_hist(old_keys.size());
  for (size_t k = 0; k < by_key.size(); ++k) {
    sorted_keys[k] = old_keys[by_key[k]];
    sorted_hist[k] = pair_hist_[by_key[k]];
  }

  std::vector<int> order;
  sort_by_cell(grid_, p_, cells_, cell_of_, order);
  std::vector<WallSlot> slots(p_.size() * kWallSlots);
  std::vector<uint8_t> in_use(p_.size());
  for (size_t k = 0; k < order.size(); ++k) {
    std::copy_n(wall_slots_.begin() + static_cast<size_t>(order[k]) * kWallSlots, kWallSlots, slots.begin() + k * kWallSlots);
    in_use[k] = wall_in_use_[order[k]];
  }
  wall_slots_.swap(slots);
  wall_in_use_.swap(in_use);

  build_pairs(grid_, p_, cells_, skin_, pair_blocks_, pair_i_, pair_j_);
  carry_pair_history(sorted_keys, sorted_hist);
  const size_t np = pair_i_.size();
  pair_touch_.assign(np, 1);  // so the first force pass clears the history of any pair apart
  pair_capacity_.assign(np, 0.0);
  plan_pair_chunks();

  bin_walls(statics_dirty_);
  statics_dirty_ = false;
  // Planes are static: which particles are within reach of which plane is known until the
  // next build (no particle moves more than skin / 2 before it). Past 32 planes, check all.
  near_planes_.assign(p_.size(), 0u);
  for (size_t i = 0; i < p_.size(); ++i)
    for (size_t k = 0; k < planes_.size(); ++k) {
      const Mesh& m = meshes_[planes_[k]];
      if (k >= 32 || (p_.x.col(i) - m.plane_point).dot(m.plane_normal) < p_.radius[i] + skin_)
        near_planes_[i] |= k >= 32 ? ~0u : (1u << k);
    }
  p_.x_at_build = p_.x;
  mesh_at_build_.resize(meshes_.size());
  for (size_t m = 0; m < meshes_.size(); ++m) mesh_at_build_[m] = meshes_[m].vertices;
  need_rebuild_ = false;
  ++builds_;
}

void Simulation::carry_pair_history(const std::vector<int64_t>& old_keys,
                                    const std::vector<ContactHistory>& old_hist) {
  const int64_t np = static_cast<int64_t>(pair_i_.size());
  pair_hist_.assign(np, ContactHistory{});
  if (old_keys.empty()) return;
#pragma omp parallel for schedule(static)
  for (int64_t k = 0; k < np; ++k) {
    const int i = pair_i_[k], j = pair_j_[k];
    const int64_t key = pair_key(p_.id[i], p_.id[j]);
    auto it = std::lower_bound(old_keys.begin(), old_keys.end(), key);
    if (it == old_keys.end() || *it != key) continue;
    // Stored as seen from the lower id (see pair_forces), so it reads the same whichever
    // particle owns the pair after this build.
    pair_hist_[k] = old_hist[it - old_keys.begin()];
  }
}

void Simulation::plan_pair_chunks() {
  const int64_t np = static_cast<int64_t>(pair_i_.size());
  const int nc = std::max(kPairChunks, threads_);
  chunk_start_.resize(nc + 1);
  chunk_lo_.assign(nc, 0);
  chunk_hi_.assign(nc, 0);
  chunk_offset_.resize(nc + 1);
  for (int c = 0; c <= nc; ++c) chunk_start_[c] = np * c / nc;
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    int lo = std::numeric_limits<int>::max(), hi = -1;
    for (int64_t k = chunk_start_[c]; k < chunk_start_[c + 1]; ++k) {
      lo = std::min(lo, std::min(pair_i_[k], pair_j_[k]));
      hi = std::max(hi, std::max(pair_i_[k], pair_j_[k]));
    }
    if (hi >= 0) {
      chunk_lo_[c] = lo;
      chunk_hi_[c] = hi + 1;
    }
  }
  chunk_offset_[0] = 0;
  for (int c = 0; c < nc; ++c) chunk_offset_[c + 1] = chunk_offset_[c] + (chunk_hi_[c] - chunk_lo_[c]);
  pair_sums_.resize(static_cast<size_t>(chunk_offset_[nc]));
}

void Simulation::bin_walls(bool statics) {
  const double inflate = grid_rmax_ + skin_;
  auto collect = [&](bool moving, std::vector<std::array<Vec3, 3>>& corners, std::vector<int>& ids) {
    for (size_t m = 0; m < meshes_.size(); ++m) {
      const Mesh& mesh = meshes_[m];
      if (mesh.is_plane || mesh.moving() != moving) continue;
      for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tri = mesh.triangles[t];
        corners.push_back({mesh.vertices.col(tri[0]), mesh.vertices.col(tri[1]), mesh.vertices.col(tri[2])});
        ids.push_back(static_cast<int>(tri_refs_.size()));
        tri_refs_.push_back({static_cast<int>(m), static_cast<int>(t)});
      }
    }
  };
  if (statics) {
    tri_refs_.clear();
    std::vector<std::array<Vec3, 3>> corners;
    std::vector<int> ids;
    collect(false, corners, ids);
    bin_triangles(grid_, corners, ids, inflate, nullptr, static_bins_);
  } else {
    // drop the moving triangles' refs from the previous build, keep the static ones
    size_t n_static = 0;
    for (const Mesh& mesh : meshes_)
      if (!mesh.is_plane && !mesh.moving()) n_static += mesh.triangles.size();
    tri_refs_.resize(n_static);
  }
  // Moving triangles (buckets) move every step and are re-found at every build: rather than
  // binning each into the cells of its box, each particle keeps the moving triangles within
  // its reach r_i + skin, found through the meshes' bounding boxes.
  struct Box {
    Vec3 lo, hi;
    size_t first, last;
  };
  std::vector<std::array<Vec3, 3>> corners;
  std::vector<int> ids;
  std::vector<Box> boxes;
  for (size_t m = 0; m < meshes_.size(); ++m) {
    const Mesh& mesh = meshes_[m];
    if (mesh.is_plane || !mesh.moving()) continue;
    const size_t first = corners.size();
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      corners.push_back({mesh.vertices.col(tri[0]), mesh.vertices.col(tri[1]), mesh.vertices.col(tri[2])});
      ids.push_back(static_cast<int>(tri_refs_.size()));
      tri_refs_.push_back({static_cast<int>(m), static_cast<int>(t)});
    }
    boxes.push_back({mesh.vertices.rowwise().minCoeff(), mesh.vertices.rowwise().maxCoeff(), first, corners.size()});
  }
  // Each thread collects the triangles of a contiguous range of particles; the ranges are then
  // joined in particle order, so the list does not depend on the thread count.
  const int64_t n = static_cast<int64_t>(p_.size());
  wall_start_.assign(n + 1, 0);
  const int nt = threads_;
  wall_items_by_thread_.resize(nt);
  for (std::vector<int>& local : wall_items_by_thread_) local.clear();  // a smaller team leaves some unused
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num(), team = omp_get_num_threads();
    std::vector<int>& local = wall_items_by_thread_[t];
    const int64_t lo = n * t / team, hi = n * (t + 1) / team;
    for (int64_t i = lo; i < hi; ++i) {
      const Vec3 x = p_.x.col(i);
      const double reach = p_.radius[i] + skin_;
      const double reach2 = reach * reach;
      const size_t before = local.size();
      const int cell = cell_of_[i];
      for (int e = static_bins_.begin(cell); e < static_bins_.end(cell); ++e) {
        const int id = static_bins_.item(e);
        const TriangleRef ref = tri_refs_[id];
        const Mesh& mesh = meshes_[ref.mesh];
        const auto& tri = mesh.triangles[ref.tri];
        const Vec3 a = mesh.vertices.col(tri[0]), b = mesh.vertices.col(tri[1]), c = mesh.vertices.col(tri[2]);
        if ((x - closest_point_on_triangle(x, a, b, c).point).squaredNorm() <= reach2) local.push_back(id);
      }
      for (const Box& bx : boxes) {
        if ((x.array() < bx.lo.array() - reach).any() || (x.array() > bx.hi.array() + reach).any()) continue;
        for (size_t k = bx.first; k < bx.last; ++k) {
          const auto& c = corners[k];
          if ((x - closest_point_on_triangle(x, c[0], c[1], c[2]).point).squaredNorm() <= reach2)
            local.push_back(ids[k]);
        }
      }
      wall_start_[i + 1] = static_cast<int>(local.size() - before);
    }
  }
  for (int64_t i = 0; i < n; ++i) wall_start_[i + 1] += wall_start_[i];
  wall_items_.resize(static_cast<size_t>(wall_start_[n]));
  size_t at = 0;
  for (int t = 0; t < nt; ++t) {
    std::copy(wall_items_by_thread_[t].begin(), wall_items_by_thread_[t].end(), wall_items_.begin() + at);
    at += wall_items_by_thread_[t].size();
  }
}

// ---------------------------------------------------------------------------------------
// stepping

void Simulation::update_walls() {
  for (Belt& b : belts_) b.advance(dt_);
  for (Mesh& m : meshes_) m.update(time_, belts_);
}

bool Simulation::healthy(const Vec3& x, const Vec3& v) const {
  bool ok = finite3(x) && finite3(v) && v.squaredNorm() <= max_speed_ * max_speed_;
  for (int k = 0; k < 3; ++k) ok &= periodic_[k] || (x[k] >= lo_[k] && x[k] <= hi_[k]);
  return ok;
}

int64_t Simulation::first_unhealthy() const {
  int64_t bad = -1;
  for (int64_t i = 0; i < static_cast<int64_t>(p_.size()); ++i)
    if (!healthy(p_.x.col(i), p_.v.col(i)) && (bad < 0 || p_.id[i] < p_.id[bad])) bad = i;
  return bad;
}

void Simulation::report_unhealthy(int64_t bad) const {
  const Vec3 x = p_.x.col(bad), v = p_.v.col(bad);
  std::ostringstream s;
  s << "particle id " << p_.id[bad] << " at t = " << time_ << " s (step " << steps_ << ") ";
  if (!finite3(x) || !finite3(v)) {
    s << "has a non-finite state (x = " << vec_str(x) << ", v = " << vec_str(v)
      << "): the run blew up; reduce dt";
    throw Error(DEM_ERR_BLOWUP, s.str());
  }
  if (v.squaredNorm() > max_speed_ * max_speed_) {
    s << "moves at " << v.norm() << " m/s, above max_speed = " << max_speed_
      << " m/s: the run blew up (too large dt or overlapping particles); reduce dt";
    throw Error(DEM_ERR_BLOWUP, s.str());
  }
  s << "left the domain " << vec_str(lo_) << ".." << vec_str(hi_) << " at x = " << vec_str(x)
    << "; put a sink where particles leave";
  throw Error(DEM_ERR_LOST, s.str());
}

bool Simulation::scan_after_drift() {
  const int64_t n = static_cast<int64_t>(p_.size());
  double max_d2 = 0.0;
  int flagged = 0;  // some particle is in a sink, lost or blown up: found again below
  // The common case (nothing flagged) is one branch-free pass; the rare one a serial second.
#pragma omp parallel for schedule(static) reduction(max : max_d2) reduction(| : flagged)
  for (int64_t i = 0; i < n; ++i) {
    const Vec3 x = p_.x.col(i);
    const bool ok = healthy(x, p_.v.col(i));
    bool in_sink = false;
    for (const Sink& s : sinks_) in_sink |= s.contains(x);
    flagged |= static_cast<int>(!ok || in_sink);
    max_d2 = std::max(max_d2, (x - p_.x_at_build.col(i)).squaredNorm());
  }
  int64_t bad = flagged ? first_unhealthy() : -1;
  bool any_sink = false;
  for (int64_t i = 0; flagged && i < n; ++i)
    for (const Sink& s : sinks_) any_sink |= s.contains(p_.x.col(i));
  if (any_sink) {
    std::vector<char> gone(n, 0);
    for (int64_t i = 0; i < n; ++i)
      for (Sink& s : sinks_)
        if (s.contains(p_.x.col(i))) {
          s.mass_by_tag[p_.tag[i]] += p_.mass[i];
          ++s.removed;
          gone[i] = 1;
          break;
        }
    std::vector<WallSlot> slots;
    std::vector<uint8_t> in_use;
    slots.reserve(wall_slots_.size());
    in_use.reserve(n);
    for (int64_t i = 0; i < n; ++i)
      if (!gone[i]) {
        slots.insert(slots.end(), wall_slots_.begin() + i * kWallSlots, wall_slots_.begin() + (i + 1) * kWallSlots);
        in_use.push_back(wall_in_use_[i]);
      }
    wall_slots_.swap(slots);
    wall_in_use_.swap(in_use);
    // Pair indices are stale once particles are removed; keep history through the id keys.
    std::vector<int64_t> ids = p_.id;
    std::vector<int> new_index(n, -1);
    int64_t next = 0;
    for (int64_t i = 0; i < n; ++i)
      if (!gone[i]) new_index[i] = static_cast<int>(next++);
    std::vector<int> pi, pj;
    std::vector<ContactHistory> ph;
    for (size_t k = 0; k < pair_i_.size(); ++k) {
      const int a = new_index[pair_i_[k]], b = new_index[pair_j_[k]];
      if (a < 0 || b < 0) continue;
      pi.push_back(a);
      pj.push_back(b);
      ph.push_back(pair_hist_[k]);
    }
    p_.remove(gone);
    pair_i_.swap(pi);
    pair_j_.swap(pj);
    pair_hist_.swap(ph);
    if (bad >= 0) bad = new_index[bad];
    need_rebuild_ = true;
  }
  if (bad >= 0) report_unhealthy(bad);
  double max_mesh = 0.0;
  for (size_t m = 0; m < meshes_.size() && m < mesh_at_build_.size(); ++m)
    if (meshes_[m].moving() && mesh_at_build_[m].cols() == meshes_[m].vertices.cols())
      max_mesh = std::max(max_mesh, (meshes_[m].vertices - mesh_at_build_[m]).colwise().norm().maxCoeff());
  const double dp = std::sqrt(max_d2);
  return need_rebuild_ || 2.0 * dp > skin_ || dp + max_mesh > skin_;
}

void Simulation::step(int64_t n) {
  if (n < 0) throw argument_error("n = " + std::to_string(n) + " is invalid: must be >= 0 steps");
  if (n == 0) return;
  omp_set_num_threads(threads_);
  check_timestep();
  if (need_rebuild_ || !grid_ready_) {
    for (Mesh& m : meshes_) m.update(time_, belts_);
    rebuild();
    compute_forces();
  }
  const double half = 0.5 * dt_;
  for (int64_t s = 0; s < n; ++s) {
    const int64_t np = static_cast<int64_t>(p_.size());
#pragma omp parallel for schedule(static)
    for (int64_t i = 0; i < np; ++i) {
      p_.v.col(i) += half * p_.inv_mass[i] * p_.force.col(i);
      p_.omega.col(i) += half * p_.inv_inertia[i] * p_.torque.col(i);
      p_.x.col(i) += dt_ * p_.v.col(i);
    }
    time_ += dt_;
    ++steps_;
    update_walls();
    if (scan_after_drift()) rebuild();
    compute_forces();
    const int64_t np2 = static_cast<int64_t>(p_.size());
#pragma omp parallel for schedule(static)
    for (int64_t i = 0; i < np2; ++i) {
      p_.v.col(i) += half * p_.inv_mass[i] * p_.force.col(i);
      p_.omega.col(i) += half * p_.inv_inertia[i] * p_.torque.col(i);
    }
  }
  // Each step's drift scan checks the state the last half kick left only one step later: the
  // state this call returns is checked here, so that a run that blew up in its last step
  // does not report success.
  const int64_t np_end = static_cast<int64_t>(p_.size());
  int flagged = 0;
#pragma omp parallel for schedule(static) reduction(| : flagged)
  for (int64_t i = 0; i < np_end; ++i) flagged |= static_cast<int>(!healthy(p_.x.col(i), p_.v.col(i)));
  if (flagged) report_unhealthy(first_unhealthy());
}

// ---------------------------------------------------------------------------------------
// forces

void Simulation::compute_forces() {
  pair_forces();
  particle_forces();
  pair_rolling();
}

void Simulation::pair_forces() {
  const int nc = static_cast<int>(chunk_lo_.size());
  const PairSums zero{Vec3::Zero(), Vec3::Zero(), 0.0};
  // Chunks go to whichever thread is free (contacts are denser at the bottom of a bed); the
  // result does not depend on which thread sums a chunk.
#pragma omp parallel for schedule(dynamic, 1)
  for (int ch = 0; ch < nc; ++ch) {
    PairSums* sums = pair_sums_.data() + chunk_offset_[ch];
    const int base = chunk_lo_[ch];
    std::fill(sums, sums + (chunk_hi_[ch] - base), zero);
    for (int64_t k = chunk_start_[ch]; k < chunk_start_[ch + 1]; ++k) {
      const int i = pair_i_[k], j = pair_j_[k];
      const Vec3 d = grid_.separation(p_.x.col(i), p_.x.col(j));
      const double ri = p_.radius[i], rj = p_.radius[j];
      const double rs = ri + rj;
      const double dist2 = d.squaredNorm();
      if (dist2 >= rs * rs) {
        if (pair_touch_[k]) pair_hist_[k].reset();  // a contact that just ended forgets its history
        pair_touch_[k] = 0;
        pair_capacity_[k] = 0.0;
        continue;
      }
      pair_touch_[k] = 1;
      const double dist = std::sqrt(dist2);
      // Coincident centres have no normal: push them apart along x, the higher id towards +x,
      // so that the pair separates the same way whichever of the two owns it.
      const Vec3 n = dist2 > 0.0 ? Vec3(d * (1.0 / dist))
                                 : Vec3((p_.id[i] > p_.id[j] ? 1.0 : -1.0) * Vec3::UnitX());
      const double mi = p_.mass[i], mj = p_.mass[j];
      // One division serves R* = ri rj / rs and m* = mi mj / (mi + mj).
      const double inv = 1.0 / (rs * (mi + mj));
      ContactInput c;
      c.n = n;
      c.overlap = rs - dist;
      c.r_eff = ri * rj * (mi + mj) * inv;
      c.m_eff = mi * mj * rs * inv;
      c.arm_i = ri - 0.5 * c.overlap;
      c.arm_j = rj - 0.5 * c.overlap;
      const PairParams& pp = materials_.pair(p_.type[i], p_.type[j]);
      // (the contact circle of coincident spheres is taken as the smaller one's cross-section)
      c.area = pp.cohesion <= 0.0 ? 0.0
               : dist2 > 0.0 ? contact_area_spheres(dist, ri, rj)
                             : kPi * std::min(ri, rj) * std::min(ri, rj);
      const Vec3 wi = p_.omega.col(i), wj = p_.omega.col(j);
      c.v_rel = p_.v.col(i) - p_.v.col(j) - (c.arm_i * wi + c.arm_j * wj).cross(c.n);
      c.w_rel = wi - wj;
      // History is kept as seen from the particle with the lower id, so that a swap of owner
      // between rebuilds (equal radii) reads it with the right sign.
      const bool flip = p_.id[i] > p_.id[j];
      ContactHistory& h = pair_hist_[k];
      if (flip) { h.shear = -h.shear; h.rolling = -h.rolling; }
      const ContactOutput o = contact_force(c, pp, dt_, h);
      if (flip) { h.shear = -h.shear; h.rolling = -h.rolling; }
      PairSums& si = sums[i - base];
      PairSums& sj = sums[j - base];
      si.force += o.force;
      si.torque += o.torque_i;
      sj.force -= o.force;
      sj.torque += o.torque_j;
      pair_capacity_[k] = o.rolling_capacity;
      if (o.rolling_capacity > 0.0) {
        si.capacity += o.rolling_capacity;
        sj.capacity += o.rolling_capacity;
      }
    }
  }
}

void Simulation::particle_forces() {
  const int64_t n = static_cast<int64_t>(p_.size());
  const int nc = static_cast<int>(chunk_lo_.size());
  if (w_free_.cols() != n) {
    w_free_.resize(3, n);
    capacity_.resize(n);
  }
  bool any_pair_capacity = false;
#pragma omp parallel for schedule(static) reduction(|| : any_pair_capacity)
  for (int64_t i = 0; i < n; ++i) {
    Vec3 f = p_.mass[i] * gravity_;
    if (air_.enabled) f += drag_force(air_, p_.v.col(i), p_.radius[i]);
    Vec3 t = Vec3::Zero();
    double pair_capacity = 0.0;
    for (int ch = 0; ch < nc; ++ch) {
      if (i < chunk_lo_[ch] || i >= chunk_hi_[ch]) continue;
      const PairSums& s = pair_sums_[chunk_offset_[ch] + (i - chunk_lo_[ch])];
      f += s.force;
      t += s.torque;
      pair_capacity += s.capacity;
    }
    CdtWallSums walls;
    wall_contacts(static_cast<int>(i), f, t, walls);
    const double capacity = pair_capacity + walls.capacity;
    if (capacity > 0.0) {
      const Vec3 w_free = p_.omega.col(i) + dt_ * p_.inv_inertia[i] * t;
      w_free_.col(i) = w_free;
      capacity_[i] = capacity;
      any_pair_capacity = any_pair_capacity || pair_capacity > 0.0;
      t += cdt_wall_torque(w_free, capacity, p_.inv_inertia[i], walls, dt_);
    }
    p_.force.col(i) = f;
    p_.torque.col(i) = t;
  }
  any_pair_capacity_ = any_pair_capacity;
}

void Simulation::pair_rolling() {
  if (!any_pair_capacity_) return;
  const int nc = static_cast<int>(chunk_lo_.size());
  const PairSums zero{Vec3::Zero(), Vec3::Zero(), 0.0};
  // Summed per chunk and then per particle in chunk order, as the pair forces.
#pragma omp parallel for schedule(dynamic, 1)
  for (int ch = 0; ch < nc; ++ch) {
    PairSums* sums = pair_sums_.data() + chunk_offset_[ch];
    const int base = chunk_lo_[ch];
    std::fill(sums, sums + (chunk_hi_[ch] - base), zero);
    for (int64_t k = chunk_start_[ch]; k < chunk_start_[ch + 1]; ++k) {
      const double capacity = pair_capacity_[k];
      if (capacity <= 0.0) continue;
      const int i = pair_i_[k], j = pair_j_[k];
      const Vec3 tr = cdt_pair_torque(w_free_.col(i), w_free_.col(j), capacity_[i], capacity_[j],
                                      p_.inv_inertia[i], p_.inv_inertia[j], capacity,
                                      p_.omega.col(i) - p_.omega.col(j), dt_);
      sums[i - base].torque += tr;
      sums[j - base].torque -= tr;
    }
  }
  const int64_t n = static_cast<int64_t>(p_.size());
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    if (capacity_[i] <= 0.0) continue;
    for (int ch = 0; ch < nc; ++ch) {
      if (i < chunk_lo_[ch] || i >= chunk_hi_[ch]) continue;
      p_.torque.col(i) += pair_sums_[chunk_offset_[ch] + (i - chunk_lo_[ch])].torque;
    }
  }
}

void Simulation::wall_contacts(int i, Vec3& force, Vec3& torque, CdtWallSums& rolling) {
  WallSlot* slots = &wall_slots_[static_cast<size_t>(i) * kWallSlots];
  const Vec3 x = p_.x.col(i);
  const double r = p_.radius[i];
  WallCandidate cand[64];
  int nc = 0;
  auto consider = [&](int tri_id) {
    const TriangleRef ref = tri_refs_[tri_id];
    const Mesh& m = meshes_[ref.mesh];
    const auto& t = m.triangles[ref.tri];
    const Vec3 a = m.vertices.col(t[0]), b = m.vertices.col(t[1]), c = m.vertices.col(t[2]);
    const ClosestPoint cp = closest_point_on_triangle(x, a, b, c);
    const double d2 = (x - cp.point).squaredNorm();
    if (d2 >= r * r || d2 == 0.0 || nc >= 64) return;
    WallCandidate& w = cand[nc++];
    w.mesh = ref.mesh;
    w.tri = ref.tri;
    w.feature = cp.feature;
    w.va = cp.v0 >= 0 ? t[cp.v0] : -1;
    w.vb = cp.v1 >= 0 ? t[cp.v1] : -1;
    w.point = cp.point;
    w.dist = std::sqrt(d2);
    w.normal = (x - cp.point) / w.dist;
    w.corner[0] = t[0]; w.corner[1] = t[1]; w.corner[2] = t[2];
  };
  for (int e = wall_start_[i]; e < wall_start_[i + 1]; ++e) consider(wall_items_[e]);
  const uint32_t near = near_planes_[i];
  for (size_t k = 0; near != 0u && k < planes_.size(); ++k) {
    if (k < 32 && !(near & (1u << k))) continue;
    const int pm = planes_[k];
    const Mesh& m = meshes_[pm];
    const double dist = (x - m.plane_point).dot(m.plane_normal);
    if (dist < r && dist > 0.0 && nc < 64) {
      WallCandidate& w = cand[nc++];
      w.mesh = pm; w.tri = 0; w.feature = Feature::kFace; w.va = w.vb = -1;
      w.point = x - dist * m.plane_normal;
      w.dist = dist;
      w.normal = m.plane_normal;
      w.corner[0] = w.corner[1] = w.corner[2] = -1;
    }
  }
  // Most particles touch no wall: the one-byte flag spares them a cache miss on their slots.
  if (nc == 0) {
    if (wall_in_use_[i]) {
      for (int s = 0; s < kWallSlots; ++s) slots[s] = WallSlot{};
      wall_in_use_[i] = 0;
    }
    return;
  }
  nc = reduce_wall_candidates(cand, nc);

  // Match the contacts to last step's slots: same triangle first, then a lost contact of the
  // same mesh (the particle slid onto the next triangle), else fresh.
  WallSlot next[kWallSlots];
  bool used[kWallSlots] = {false};
  int matched[kWallSlots];
  for (int k = 0; k < nc; ++k) {
    matched[k] = -1;
    for (int s = 0; s < kWallSlots; ++s)
      if (!used[s] && slots[s].mesh == cand[k].mesh && slots[s].tri == cand[k].tri) { matched[k] = s; used[s] = true; break; }
  }
  for (int k = 0; k < nc; ++k) {
    if (matched[k] >= 0) continue;
    for (int s = 0; s < kWallSlots; ++s)
      if (!used[s] && slots[s].mesh == cand[k].mesh) { matched[k] = s; used[s] = true; break; }
  }
  const Vec3 v = p_.v.col(i), w = p_.omega.col(i);
  for (int k = 0; k < nc; ++k) {
    const WallCandidate& cw = cand[k];
    const Mesh& m = meshes_[cw.mesh];
    next[k].mesh = cw.mesh;
    next[k].tri = cw.tri;
    next[k].history = matched[k] >= 0 ? slots[matched[k]].history : ContactHistory{};
    ContactInput c;
    c.n = (x - cw.point) / cw.dist;
    c.overlap = r - cw.dist;
    c.r_eff = r;
    c.m_eff = p_.mass[i];
    // The contact point halfway into the overlap, as LIGGGHTS' default surface model and as
    // between two spheres: Y* treats the wall as an elastic body, and a wall of the
    // particle's material takes half the deformation (a rigid one would put it at r - overlap).
    c.arm_i = r - 0.5 * c.overlap;
    c.arm_j = 0.0;
    const PairParams& pp = materials_.pair(p_.type[i], m.type);
    c.area = pp.cohesion > 0.0 ? contact_area_wall(c.overlap, r) : 0.0;
    const Vec3 v_wall = m.is_plane ? Vec3::Zero() : m.pose.velocity_at(cw.point);
    const Vec3 w_wall = m.is_plane ? Vec3::Zero() : m.pose.omega;
    c.v_rel = v - c.arm_i * w.cross(c.n) - v_wall;
    c.w_rel = w - w_wall;
    const ContactOutput out = contact_force(c, pp, dt_, next[k].history);
    force += out.force;
    torque += out.torque_i;
    rolling.rolling += out.rolling;
    rolling.capacity += out.rolling_capacity;
    rolling.w_ref += out.rolling_capacity * w_wall;
  }
  for (int s = 0; s < kWallSlots; ++s) slots[s] = s < nc ? next[s] : WallSlot{};
  wall_in_use_[i] = 1;
}

// ---------------------------------------------------------------------------------------
// reading

double Simulation::variable(const std::string& name) const {
  if (name == "time") return time_;
  if (name == "steps") return static_cast<double>(steps_);
  if (name == "dt") return dt_;
  if (name == "natoms") return static_cast<double>(p_.size());
  if (name == "neighbor_builds") return static_cast<double>(builds_);
  if (name == "pairs") return static_cast<double>(pair_i_.size());
  if (name == "skin") return skin_;
  if (name == "ke" || name == "ke_trans" || name == "ke_rot") {
    double kt = 0.0, kr = 0.0;
    for (size_t i = 0; i < p_.size(); ++i) {
      kt += 0.5 * p_.mass[i] * p_.v.col(i).squaredNorm();
      kr += 0.5 / p_.inv_inertia[i] * p_.omega.col(i).squaredNorm();
    }
    return name == "ke" ? kt + kr : (name == "ke_trans" ? kt : kr);
  }
  if (name == "mass") {
    double m = 0.0;
    for (double mi : p_.mass) m += mi;
    return m;
  }
  throw argument_error("unknown variable '" + name + "'; known: time, steps, dt, natoms, neighbor_builds, pairs, skin, ke, ke_trans, ke_rot, mass");
}

}  // namespace dem
