#include "neighbour_grid.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "error.h"
#include "mesh.h"

namespace dem {

void CellGrid::setup(const Vec3& lo, const Vec3& hi, const std::array<bool, 3>& periodic,
                     double cell_size) {
  static const char* kAxis[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const double len = hi[k] - lo[k];
    if (!(std::isfinite(len) && len > 0.0)) {
      std::ostringstream s;
      s << "domain cannot be gridded: its length along " << kAxis[k] << " is " << len
        << " m (hi - lo must be finite and > 0)";
      throw argument_error(s.str());
    }
  }
  if (!(std::isfinite(cell_size) && cell_size > 0.0)) {
    std::ostringstream s;
    s << "domain cannot be gridded: the cell size 2 r_min + skin = " << cell_size
      << " m must be finite and > 0";
    throw argument_error(s.str());
  }
  lo_ = lo;
  len_ = hi - lo;
  periodic_ = periodic;
  any_periodic_ = periodic[0] || periodic[1] || periodic[2];
  // Keep the grid within memory: grow the cell until there are at most kMaxCells cells. The
  // count is a product of three axis counts, so it is taken in floating point: in 64-bit
  // integers it wraps for a domain some 2^21 cells long on every axis.
  const double max_cells = static_cast<double>(kMaxCells);
  auto cells_for = [&](double h) {
    double total = 1.0;
    for (int k = 0; k < 3; ++k) total *= std::max(1.0, std::floor(len_[k] / h));
    return total;
  };
  double h = cell_size;
  while (cells_for(h) > max_cells) h *= 1.25;
  cell_size_ = h;
  for (int k = 0; k < 3; ++k) {
    n_[k] = static_cast<int>(std::max(1.0, std::floor(len_[k] / h)));  // <= kMaxCells
    h_[k] = len_[k] / n_[k];
  }
}

std::array<int, 3> CellGrid::coords(const Vec3& x) const {
  std::array<int, 3> c;
  for (int k = 0; k < 3; ++k) {
    const double f = std::floor((x[k] - lo_[k]) / h_[k]);
    if (periodic_[k]) {  // wrapped positions: f is within a cell of [0, n)
      int i = static_cast<int>(std::clamp(f, -1.0 * n_[k], 2.0 * n_[k])) % n_[k];
      if (i < 0) i += n_[k];
      c[k] = i;
    } else {  // clamped before the conversion, so a far-away point is no int overflow
      c[k] = static_cast<int>(std::clamp(f, 0.0, n_[k] - 1.0));
    }
  }
  return c;
}

void CellGrid::axis_range(int k, int c, int reach, std::vector<int>& out) const {
  out.clear();
  if (periodic_[k]) {
    if (2 * reach + 1 >= n_[k]) {
      for (int i = 0; i < n_[k]; ++i) out.push_back(i);
      return;
    }
    for (int d = -reach; d <= reach; ++d) out.push_back(((c + d) % n_[k] + n_[k]) % n_[k]);
  } else {
    for (int i = std::max(0, c - reach); i <= std::min(n_[k] - 1, c + reach); ++i) out.push_back(i);
  }
}

void CellIndex::resize(int64_t cells) {
  begin_.assign(static_cast<size_t>(cells), 0);
  count_.assign(static_cast<size_t>(cells), 0);
  items_.clear();
  touched_.clear();
}

void CellIndex::fill(const std::vector<std::pair<int, int>>& hits) {
  for (int c : touched_) count_[c] = 0;
  touched_.clear();
  items_.resize(hits.size());
  for (size_t k = 0; k < hits.size(); ++k) {
    const int c = hits[k].first;
    if (count_[c] == 0) {
      begin_[c] = static_cast<int>(k);
      touched_.push_back(c);
    }
    ++count_[c];
    items_[k] = hits[k].second;
  }
}

void sort_by_cell(const CellGrid& grid, Particles& p, CellIndex& cells,
                  std::vector<int>& cell_of, std::vector<int>& order) {
  const size_t n = p.size();
  std::vector<std::pair<int, int>> hits(n);
  for (size_t i = 0; i < n; ++i) hits[i] = {grid.index_of(p.x.col(i)), static_cast<int>(i)};
  std::sort(hits.begin(), hits.end());
  order.resize(n);
  cell_of.resize(n);
  for (size_t k = 0; k < n; ++k) {
    order[k] = hits[k].second;
    cell_of[k] = hits[k].first;
    hits[k].second = static_cast<int>(k);  // after the permutation, item k is particle k
  }
  p.permute(order);
  cells.fill(hits);
}

void build_pairs(const CellGrid& grid, const Particles& p, const CellIndex& cells, double skin,
                 double r_min, PairBlocks& found, std::vector<int>& pi, std::vector<int>& pj) {
  const int n = static_cast<int>(p.size());
  // One pass over contiguous blocks of particles, each into its own buffer, joined in block
  // order: the list is in particle order whatever thread ran which block, and each distance
  // is tested once (a count pass and a fill pass tested each twice).
  const int blocks = std::max(1, std::min(n / 64, 8 * omp_get_max_threads()));
  // Each block's buffer keeps its length from build to build; used counts what this build wrote.
  if (static_cast<int>(found.size()) < blocks) found.resize(blocks);
  std::vector<int> count(n + 1, 0);
#pragma omp parallel
  {
    std::vector<int> ax, ay, az;
#pragma omp for schedule(dynamic, 1)
    for (int b = 0; b < blocks; ++b) {
      std::vector<std::pair<int, int>>& out = found[b];
      size_t used = 0;
      const int lo = static_cast<int>(int64_t(n) * b / blocks), hi = static_cast<int>(int64_t(n) * (b + 1) / blocks);
      double reach_radius = -1.0;  // the radius the reach below is for
      std::array<int, 3> reach{};
      for (int i = lo; i < hi; ++i) {
        const Vec3 xi = p.x.col(i);
        const double ri = p.radius[i];
        const std::array<int, 3> c = grid.coords(xi);
        if (ri != reach_radius) {  // the same for every particle of a radius
          // reach in cells, at most the axis (a radius spread of 1e9 would overflow an int)
          for (int k = 0; k < 3; ++k)
            reach[k] = static_cast<int>(std::min<double>(grid.dims()[k], std::ceil((2 * ri + skin) / grid.size()[k])));
          reach_radius = ri;
        }
        grid.axis_range(0, c[0], reach[0], ax);
        grid.axis_range(1, c[1], reach[1], ay);
        grid.axis_range(2, c[2], reach[2], az);
        const size_t first = used;
        // A particle of the smallest radius owns only its equals of higher index: its scan
        // starts after itself (the test below would reject the others one by one).
        const int j_from = ri <= r_min ? i + 1 : 0;
        for (int cz : az)
          for (int cy : ay)
            for (int cx : ax) {
              const int cell = grid.index({cx, cy, cz});
              const int jb = std::max(cells.begin(cell), j_from), je = cells.end(cell);
              if (jb >= je) continue;
              // Room for every candidate, so that each is written and kept or not without a
              // branch (which are kept follows no pattern).
              if (out.size() < used + (je - jb)) out.resize(std::max(2 * out.size(), used + (je - jb) + 64));
              std::pair<int, int>* dst = out.data() + used;
              size_t kept = 0;
              for (int j = jb; j < je; ++j) {
                const double rj = p.radius[j];
                const double cut = ri + rj + skin;
                const bool owned = rj < ri || (rj == ri && j > i);
                dst[kept] = {i, j};
                kept += owned & (grid.separation(xi, p.x.col(j)).squaredNorm() < cut * cut);
              }
              used += kept;
            }
        // within one owner the order follows the cell walk; sort by j so it is canonical (the
        // walk is in cell order, and so in j order, unless a periodic axis wraps)
        if (!std::is_sorted(out.begin() + first, out.begin() + used))
          std::sort(out.begin() + first, out.begin() + used);
        count[i + 1] = static_cast<int>(used - first);
      }
    }
  }
  for (int i = 0; i < n; ++i) count[i + 1] += count[i];
  pi.resize(count[n]);
  pj.resize(count[n]);
#pragma omp parallel for schedule(static)
  for (int b = 0; b < blocks; ++b) {
    const int lo = static_cast<int>(int64_t(n) * b / blocks), hi = static_cast<int>(int64_t(n) * (b + 1) / blocks);
    const std::pair<int, int>* pairs = found[b].data();
    const int m = count[hi] - count[lo];
    for (int e = 0; e < m; ++e) {
      pi[count[lo] + e] = pairs[e].first;
      pj[count[lo] + e] = pairs[e].second;
    }
  }
}

namespace {

double point_triangle_distance(const Vec3& q, const std::array<Vec3, 3>& t) {
  return (q - closest_point_on_triangle(q, t[0], t[1], t[2]).point).norm();
}

}  // namespace

void bin_triangles(const CellGrid& grid, const std::vector<std::array<Vec3, 3>>& corners,
                   const std::vector<int>& ids, double inflate, const CellIndex* occupied,
                   CellIndex& out) {
  const Vec3& h = grid.size();
  const double half_diag = 0.5 * h.norm();
  std::vector<std::pair<int, int>> hits;  // (cell, triangle id)
  for (size_t t = 0; t < corners.size(); ++t) {
    const auto& tri = corners[t];
    Vec3 lo = tri[0].cwiseMin(tri[1]).cwiseMin(tri[2]).array() - inflate;
    Vec3 hi = tri[0].cwiseMax(tri[1]).cwiseMax(tri[2]).array() + inflate;
    std::array<int, 3> c0, c1;
    bool outside = false;
    for (int k = 0; k < 3; ++k) {
      const double a = (lo[k] - grid.lo()[k]) / h[k], b = (hi[k] - grid.lo()[k]) / h[k];
      const int n = grid.dims()[k];
      if (!grid.periodic()[k] && (b < 0 || a >= n)) outside = true;
      // clamped before the conversion: a triangle far outside the domain is no int overflow
      c0[k] = static_cast<int>(std::clamp(std::floor(a), 0.0, n - 1.0));
      c1[k] = static_cast<int>(std::clamp(std::floor(b), 0.0, n - 1.0));
      if (grid.periodic()[k] && b - a >= n - 1) { c0[k] = 0; c1[k] = n - 1; }
    }
    if (outside) continue;
    for (int cz = c0[2]; cz <= c1[2]; ++cz)
      for (int cy = c0[1]; cy <= c1[1]; ++cy)
        for (int cx = c0[0]; cx <= c1[0]; ++cx) {
          const int cell = grid.index({cx, cy, cz});
          if (occupied && occupied->empty(cell)) continue;
          const Vec3 centre = grid.lo() + Vec3((cx + 0.5) * h[0], (cy + 0.5) * h[1], (cz + 0.5) * h[2]);
          if (point_triangle_distance(centre, tri) <= inflate + half_diag)
            hits.emplace_back(cell, ids[t]);
        }
  }
  std::sort(hits.begin(), hits.end());
  out.fill(hits);
}

}  // namespace dem
