// Which walls each particle may touch before the next neighbour build: static triangles are
// binned by cell when they change, moving ones are found through their meshes' bounding boxes
// at every build, and both are kept per particle when within its reach r + skin (CSR lists);
// planes get a bit per particle.
#include <omp.h>

#include <algorithm>

#include "simulation.h"

namespace dem {

void Simulation::bin_walls(bool statics) {
  if (statics) {
    bin_static_triangles();
  } else {
    // drop the moving triangles' refs from the previous build, keep the static ones
    size_t n_static = 0;
    for (const Mesh& mesh : meshes_)
      if (!mesh.is_plane && !mesh.moving()) n_static += mesh.triangles.size();
    tri_refs_.resize(n_static);
  }
  collect_moving_triangles();
  list_walls_in_reach();
}

void Simulation::add_triangles(size_t m, std::vector<std::array<Vec3, 3>>& corners,
                               std::vector<int>& ids) {
  const Mesh& mesh = meshes_[m];
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    corners.push_back({mesh.vertices.col(tri[0]), mesh.vertices.col(tri[1]), mesh.vertices.col(tri[2])});
    ids.push_back(static_cast<int>(tri_refs_.size()));
    tri_refs_.push_back({static_cast<int>(m), static_cast<int>(t)});
  }
}

void Simulation::bin_static_triangles() {
  tri_refs_.clear();
  static_corners_.clear();
  std::vector<int> ids;
  for (size_t m = 0; m < meshes_.size(); ++m)
    if (!meshes_[m].is_plane && !meshes_[m].moving()) add_triangles(m, static_corners_, ids);
  bin_triangles(grid_, static_corners_, ids, grid_rmax_ + skin_, nullptr, static_bins_);
}

// Moving triangles (buckets, a drum) move every step and are binned again at every build,
// into the occupied cells only.
void Simulation::collect_moving_triangles() {
  moving_corners_.clear();
  moving_ids_.clear();
  first_moving_id_ = static_cast<int>(tri_refs_.size());
  for (size_t m = 0; m < meshes_.size(); ++m)
    if (!meshes_[m].is_plane && meshes_[m].moving()) add_triangles(m, moving_corners_, moving_ids_);
  bin_triangles(grid_, moving_corners_, moving_ids_, grid_rmax_ + skin_, &cells_, moving_bins_);
}

void Simulation::walls_in_reach_of(int64_t i, std::vector<int>& out) const {
  const Vec3 x = p_.x.col(i);
  const double reach = p_.radius[i] + skin_;
  const double reach2 = reach * reach;
  const double reject2 = reach2 * kBoxRejectMargin;  // the bounding box first (mesh.h)
  const int cell = cell_of_[i];
  for (int e = static_bins_.begin(cell); e < static_bins_.end(cell); ++e) {
    const int id = static_bins_.item(e);
    const auto& c = static_corners_[id];
    if (triangle_box_distance2(x, c[0], c[1], c[2]) <= reject2 &&
        (x - closest_point_on_triangle(x, c[0], c[1], c[2]).point).squaredNorm() <= reach2)
      out.push_back(id);
  }
  // ids ascending within a cell, so the list keeps the order of the triangles
  for (int e = moving_bins_.begin(cell); e < moving_bins_.end(cell); ++e) {
    const int id = moving_bins_.item(e);
    const auto& c = moving_corners_[id - first_moving_id_];
    if (triangle_box_distance2(x, c[0], c[1], c[2]) <= reject2 &&
        (x - closest_point_on_triangle(x, c[0], c[1], c[2]).point).squaredNorm() <= reach2)
      out.push_back(id);
  }
}

void Simulation::list_walls_in_reach() {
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
      const size_t before = local.size();
      walls_in_reach_of(i, local);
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

void Simulation::mark_near_planes() {
  // Planes are static: which particles are within reach of which plane is known until the
  // next build (no particle moves more than skin / 2 before it). Past 32 planes, check all.
  near_planes_.assign(p_.size(), 0u);
  for (size_t i = 0; i < p_.size(); ++i)
    for (size_t k = 0; k < planes_.size(); ++k) {
      const Mesh& m = meshes_[planes_[k]];
      if (k >= 32 || (p_.x.col(i) - m.plane_point).dot(m.plane_normal) < p_.radius[i] + skin_)
        near_planes_[i] |= k >= 32 ? ~0u : (1u << k);
    }
}

double Simulation::max_mesh_displacement() const {
  double max_mesh = 0.0;
  for (size_t m = 0; m < meshes_.size() && m < mesh_at_build_.size(); ++m)
    if (meshes_[m].moving() && mesh_at_build_[m].cols() == meshes_[m].vertices.cols())
      max_mesh = std::max(max_mesh, (meshes_[m].vertices - mesh_at_build_[m]).colwise().norm().maxCoeff());
  return max_mesh;
}

}  // namespace dem
