// The neighbour lists: the cell grid sized for the radii present, the particles sorted by
// cell, the pair list with its contact history carried over by particle-id pair, the chunks
// of the pair list that the force pass sums (see PairSums in simulation.h), and the walls
// within reach of each particle (wall_binning.cpp).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "error.h"
#include "simulation.h"

namespace dem {

namespace {

int64_t pair_key(int64_t a, int64_t b) {
  if (a > b) std::swap(a, b);
  return (a << 32) | b;
}

}  // namespace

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
  moving_bins_.resize(grid_.count());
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
  wrap_periodic();

  std::vector<int64_t> sorted_keys;
  std::vector<ContactHistory> sorted_hist;
  pair_history_by_key(sorted_keys, sorted_hist);

  std::vector<int> order;
  sort_by_cell(grid_, p_, cells_, cell_of_, order);
  reorder_wall_slots(order);

  build_pairs(grid_, p_, cells_, skin_, pair_blocks_, pair_i_, pair_j_);
  carry_pair_history(sorted_keys, sorted_hist);
  const size_t np = pair_i_.size();
  pair_touch_.assign(np, 1);  // so the first force pass clears the history of any pair apart
  pair_capacity_.assign(np, 0.0);
  plan_pair_chunks();

  bin_walls(statics_dirty_);
  statics_dirty_ = false;
  mark_near_planes();
  p_.x_at_build = p_.x;
  mesh_at_build_.resize(meshes_.size());
  for (size_t m = 0; m < meshes_.size(); ++m) mesh_at_build_[m] = meshes_[m].vertices;
  need_rebuild_ = false;
  ++builds_;
}

void Simulation::wrap_periodic() {
  for (size_t i = 0; i < p_.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (periodic_[k]) {
        const double L = hi_[k] - lo_[k];
        double& xk = p_.x(k, i);
        xk -= L * std::floor((xk - lo_[k]) / L);
      }
}

// The pair history keyed by particle ids (sorted), so that it survives sorting and removals.
// Only the pairs that touched at the last force pass: a pair apart has had its history reset
// to zero there (pair_forces), which is what a pair not found gets in carry_pair_history.
void Simulation::pair_history_by_key(std::vector<int64_t>& sorted_keys,
                                     std::vector<ContactHistory>& sorted_hist) const {
  std::vector<std::pair<int64_t, int>> by_key;
  by_key.reserve(pair_i_.size());
  for (size_t k = 0; k < pair_i_.size(); ++k)
    if (pair_touch_[k]) by_key.emplace_back(pair_key(p_.id[pair_i_[k]], p_.id[pair_j_[k]]), static_cast<int>(k));
  std::sort(by_key.begin(), by_key.end());  // keys are unique: one pair each
  sorted_keys.resize(by_key.size());
  sorted_hist.resize(by_key.size());
  for (size_t k = 0; k < by_key.size(); ++k) {
    sorted_keys[k] = by_key[k].first;
    sorted_hist[k] = pair_hist_[by_key[k].second];
  }
}

// The wall contact slots follow their particles into the cell order.
void Simulation::reorder_wall_slots(const std::vector<int>& order) {
  std::vector<WallSlot> slots(p_.size() * kWallSlots);
  std::vector<uint8_t> in_use(p_.size());
  // a particle whose slots are not in use has them all empty, as the new array starts
  for (size_t k = 0; k < order.size(); ++k) {
    in_use[k] = wall_in_use_[order[k]];
    if (in_use[k])
      std::copy_n(wall_slots_.begin() + static_cast<size_t>(order[k]) * kWallSlots, kWallSlots, slots.begin() + k * kWallSlots);
  }
  wall_slots_.swap(slots);
  wall_in_use_.swap(in_use);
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
  const size_t n = p_.size();
  chunk_first_.assign(n, nc);
  chunk_last_.assign(n, -1);
  for (int c = 0; c < nc; ++c)
    for (int i = chunk_lo_[c]; i < chunk_hi_[c]; ++i) {
      chunk_first_[i] = std::min(chunk_first_[i], c);
      chunk_last_[i] = c;
    }
}

}  // namespace dem
