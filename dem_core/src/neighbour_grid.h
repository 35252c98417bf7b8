// Linked-cell neighbour search with a skin, sized for wide radius spreads (6:1 here).
//
// Cells are as small as the smallest pair needs (2 r_min + skin). A pair belongs to its larger
// particle (ties: the lower index), which searches out to its own reach 2 r_i + skin; small
// particles, the many, look at 27 cells, the few large ones at more. Each pair is found once.
// Particles are sorted by cell before each build, so a cell's particles are contiguous.
// Triangles of wall meshes are binned into the same cells, inflated by r_max + skin.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "particles.h"
#include "vec.h"

namespace dem {

class CellGrid {
 public:
  static constexpr int64_t kMaxCells = int64_t(1) << 24;  // cells grow until there are no more
  // Throws dem::Error (argument) when the domain cannot be gridded: a non-finite length or
  // cell size.
  void setup(const Vec3& lo, const Vec3& hi, const std::array<bool, 3>& periodic,
             double cell_size);
  std::array<int, 3> coords(const Vec3& x) const;
  int index(const std::array<int, 3>& c) const { return (c[2] * n_[1] + c[1]) * n_[0] + c[0]; }
  int index_of(const Vec3& x) const { return index(coords(x)); }
  int64_t count() const { return static_cast<int64_t>(n_[0]) * n_[1] * n_[2]; }
  const std::array<int, 3>& dims() const { return n_; }
  const Vec3& size() const { return h_; }
  const Vec3& lo() const { return lo_; }
  const Vec3& length() const { return len_; }
  const std::array<bool, 3>& periodic() const { return periodic_; }
  double cell_size() const { return cell_size_; }
  // Minimum-image separation on periodic axes. Positions are wrapped at each build and move
  // less than a skin between builds, so one conditional shift suffices (no rounding call in
  // the innermost loops).
  Vec3 separation(const Vec3& a, const Vec3& b) const {
    Vec3 d = a - b;
    if (!any_periodic_) return d;  // one test instead of three in the pair loops
    for (int k = 0; k < 3; ++k)
      if (periodic_[k]) {
        if (d[k] > 0.5 * len_[k]) d[k] -= len_[k];
        else if (d[k] < -0.5 * len_[k]) d[k] += len_[k];
      }
    return d;
  }
  // The cell coordinates along axis k within `reach` cells of c, each once.
  void axis_range(int k, int c, int reach, std::vector<int>& out) const;

 private:
  Vec3 lo_ = Vec3::Zero(), len_ = Vec3::Ones(), h_ = Vec3::Ones();
  std::array<int, 3> n_{1, 1, 1};
  std::array<bool, 3> periodic_{false, false, false};
  bool any_periodic_ = false;
  double cell_size_ = 0.0;
};

// Which items (particles, or triangles) lie in each cell, without touching every cell of a
// large, mostly empty domain: begin/count are kept for all cells but only the cells used by
// the last fill are cleared, so a rebuild costs O(items), not O(cells).
class CellIndex {
 public:
  void resize(int64_t cells);
  // Fills from (cell, item) hits sorted by cell; items are stored in that order.
  void fill(const std::vector<std::pair<int, int>>& sorted_hits);
  int begin(int cell) const { return begin_[cell]; }
  int end(int cell) const { return begin_[cell] + count_[cell]; }
  int item(int k) const { return items_[k]; }
  bool empty(int cell) const { return count_[cell] == 0; }

 private:
  std::vector<int> begin_, count_, items_, touched_;
};

// Sorts particles by cell (permuting every array) and indexes the cells: the particles of
// cell c are [cells.begin(c), cells.end(c)). Gives each particle's cell and the permutation
// applied (new position k holds old particle order[k]).
void sort_by_cell(const CellGrid& grid, Particles& p, CellIndex& cells,
                  std::vector<int>& cell_of, std::vector<int>& order);

// Per-block pair buffers of build_pairs, kept by the caller so that their memory is reused
// from one build to the next.
using PairBlocks = std::vector<std::vector<std::pair<int, int>>>;

// Candidate pairs (i owns j) closer than r_i + r_j + skin, ordered by i then j. r_min: the
// smallest radius of p (the caller has it from sizing the grid).
void build_pairs(const CellGrid& grid, const Particles& p, const CellIndex& cells, double skin,
                 double r_min, PairBlocks& blocks, std::vector<int>& pi, std::vector<int>& pj);

// Bins triangles (global ids) into the cells whose centre lies within `inflate` + half a cell
// diagonal of the triangle. With `occupied`, only cells holding particles are kept.
struct TriangleRef {
  int mesh;
  int tri;
};
void bin_triangles(const CellGrid& grid, const std::vector<std::array<Vec3, 3>>& corners,
                   const std::vector<int>& ids, double inflate, const CellIndex* occupied,
                   CellIndex& out);

}  // namespace dem
