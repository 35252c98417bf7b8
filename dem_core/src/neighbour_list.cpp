// The neighbour lists: the cell grid sized for the radii present, the particles sorted by
// cell, the pair list with its contact history carried over pair by pair, the chunks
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

  std::vector<int> order;
  sort_by_cell(grid_, p_, cells_, cell_of_, order);
  reorder_wall_slots(order);

  // the last build's pairs, in the particle indices before this sort
  // (swapped, not moved: the new list is built in the buffers of the one before)
  OldPairs& old = old_pairs_;
  old.i.swap(pair_i_);
  old.j.swap(pair_j_);
  old.touch.swap(pair_touch_);
  old.shear.swap(pair_shear_);
  old.rolling.swap(pair_rolling_);
  build_pairs(grid_, p_, cells_, skin_, rmin, pair_blocks_, pair_i_, pair_j_);
  carry_pair_history(order, old);
  const size_t np = pair_i_.size();
  pair_touch_.assign(np, 1);  // so the first force pass clears the history of any pair apart
  pair_capacity_.assign(np, 0.0);
  pair_touching_.resize(np);
  pair_constants();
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

// The wall contact slots follow their particles into the cell order.
void Simulation::reorder_wall_slots(const std::vector<int>& order) {
  const size_t n = p_.size();
  std::vector<WallSlot>& slots = spare_wall_slots_;
  std::vector<uint8_t>& in_use = spare_wall_in_use_;
  slots.resize(n * kWallSlots);  // new entries are empty and not in use
  in_use.resize(n, 0);
  for (size_t k = 0; k < n; ++k) {
    const size_t from = static_cast<size_t>(order[k]);
    WallSlot* to = slots.data() + k * kWallSlots;
    const int used = wall_in_use_[from], spare_used = in_use[k];
    std::copy_n(wall_slots_.begin() + from * kWallSlots, used, to);
    // the spare's slots of k that held contacts and are not overwritten: emptied
    if (spare_used > used) std::fill_n(to + used, spare_used - used, WallSlot{});
    in_use[k] = static_cast<uint8_t>(used);
  }
  wall_slots_.swap(slots);
  wall_in_use_.swap(in_use);
}

// The history of each new pair is that of the same two particles in the last build's list
// (as either owner: with equal radii the owner can change with the indices), if they touched at
// the last force pass; otherwise zero, as pair_forces leaves a pair apart. order maps the new
// indices to those of the old list.
void Simulation::carry_pair_history(const std::vector<int>& order, const OldPairs& old) {
  const int64_t np = static_cast<int64_t>(pair_i_.size());
  pair_shear_.assign(np, Vec3::Zero());
  pair_rolling_.assign(np, Vec3::Zero());
  // the old touching pairs by owner (CSR of their partners and list positions)
  const size_t n = p_.size();
  std::vector<int> start(n + 1, 0);
  for (size_t k = 0; k < old.i.size(); ++k)
    if (old.touch[k]) ++start[old.i[k] + 1];
  for (size_t a = 0; a < n; ++a) start[a + 1] += start[a];
  if (start[n] == 0) return;
  std::vector<int> partner(start[n]), slot(start[n]);
  std::vector<int> at(start.begin(), start.end() - 1);
  for (size_t k = 0; k < old.i.size(); ++k)
    if (old.touch[k]) {
      const int s = at[old.i[k]]++;
      partner[s] = old.j[k];
      slot[s] = static_cast<int>(k);
    }
  auto find = [&](int owner, int other) {
    for (int s = start[owner]; s < start[owner + 1]; ++s)
      if (partner[s] == other) return slot[s];
    return -1;
  };
#pragma omp parallel for schedule(static)
  for (int64_t k = 0; k < np; ++k) {
    const int a = order[pair_i_[k]], b = order[pair_j_[k]];
    // Kept as seen from the owner (see pair_forces): negated (exactly) when the other one of
    // the two owns the pair now, as with equal radii the indices can decide either way.
    int found = find(a, b);
    if (found >= 0) {
      pair_shear_[k] = old.shear[found];
      pair_rolling_[k] = old.rolling[found];
    } else if ((found = find(b, a)) >= 0) {
      pair_shear_[k] = -old.shear[found];
      pair_rolling_[k] = -old.rolling[found];
    }
  }
}

void Simulation::pair_constants() {
  const int64_t np = static_cast<int64_t>(pair_i_.size());
  pair_r_eff_.resize(np);
  pair_m_eff_.resize(np);
  pair_flip_.resize(np);
#pragma omp parallel for schedule(static)
  for (int64_t k = 0; k < np; ++k) {
    const int i = pair_i_[k], j = pair_j_[k];
    const double ri = p_.radius[i], rj = p_.radius[j], rs = ri + rj;
    const double mi = p_.mass[i], mj = p_.mass[j];
    // One division serves R* = ri rj / rs and m* = mi mj / (mi + mj).
    const double inv = 1.0 / (rs * (mi + mj));
    pair_r_eff_[k] = ri * rj * (mi + mj) * inv;
    pair_m_eff_[k] = mi * mj * rs * inv;
    pair_flip_[k] = p_.id[i] > p_.id[j];
  }
}

void Simulation::plan_pair_chunks() {
  const int64_t np = static_cast<int64_t>(pair_i_.size());
  const int nc = std::max(kPairChunks, threads_);
  chunk_start_.resize(nc + 1);
  chunk_touching_.assign(nc, 0);
  chunk_lo_.assign(nc, 0);
  chunk_hi_.assign(nc, 0);
  chunk_offset_.resize(nc + 1);
  for (int c = 0; c <= nc; ++c) chunk_start_[c] = np * c / nc;
  // the separation buffers of pair_forces hold a chunk
  longest_chunk_ = 0;
  for (int c = 0; c < nc; ++c) longest_chunk_ = std::max(longest_chunk_, chunk_start_[c + 1] - chunk_start_[c]);
  for (std::vector<Vec3>& buffer : separation_by_thread_) buffer.resize(longest_chunk_);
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
  pair_sums_.assign(static_cast<size_t>(chunk_offset_[nc]), PairSums{Vec3::Zero(), Vec3::Zero(), 0.0});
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
