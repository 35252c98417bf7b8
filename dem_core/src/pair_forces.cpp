// The force pass: pair contacts summed per chunk of the pair list (PairSums, simulation.h),
// then per particle with gravity, air drag and its wall contacts (wall_forces.cpp), then the
// cdt rolling couples of the pair contacts (rolling_static.h).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "simulation.h"

namespace dem {

namespace {

constexpr int64_t kWallPrefetch = 16;  // particles ahead (particle_forces)

}  // namespace

void Simulation::compute_forces() {
  pair_forces();
  particle_forces();
  pair_rolling();
}

void Simulation::pair_forces() {
  const int nc = static_cast<int>(chunk_lo_.size());
  const PairSums zero{Vec3::Zero(), Vec3::Zero(), 0.0};
  if (!sums_zero_) std::fill(pair_sums_.begin(), pair_sums_.end(), zero);
  sums_zero_ = false;
  // One separation buffer per thread of the team, reused from chunk to chunk (it stays in the
  // cache); more are made only when the thread count grows (set_threads between steps).
  const size_t team = static_cast<size_t>(omp_get_max_threads());
  if (separation_by_thread_.size() < team)
    separation_by_thread_.resize(team, std::vector<Vec3>(static_cast<size_t>(longest_chunk_)));
  // Chunks go to whichever thread is free (contacts are denser at the bottom of a bed); the
  // result does not depend on which thread sums a chunk.
#pragma omp parallel for schedule(dynamic, 1)
  for (int ch = 0; ch < nc; ++ch) {
    PairSums* sums = pair_sums_.data() + chunk_offset_[ch];
    const int base = chunk_lo_[ch];
    // First which pairs touch, without a branch on it (which pairs do follows no pattern along
    // the list, and a mispredicted branch would flush the contact in flight before it): their
    // positions in list order, so that the contact loop below adds the sums in the same order,
    // with their separations (kept in a buffer the size of a chunk, reused chunk after chunk,
    // which stays in the cache, where the positions would be gathered again).
    const int64_t first = chunk_start_[ch];
    int* touching = pair_touching_.data() + first;
    Vec3* sep = separation_by_thread_[omp_get_thread_num()].data();
    int count = 0;
    for (int64_t k = first; k < chunk_start_[ch + 1]; ++k) {
      const int i = pair_i_[k], j = pair_j_[k];
      const double rs = p_.radius[i] + p_.radius[j];
      const Vec3 d = grid_.separation(p_.x.col(i), p_.x.col(j));
      const uint8_t touch = !(d.squaredNorm() >= rs * rs);
      // A contact that just ended forgets its history (rare: most pairs stay as they were).
      if (pair_touch_[k] > touch) {
        pair_shear_[k].setZero();
        pair_rolling_[k].setZero();
        pair_capacity_[k] = 0.0;
      }
      pair_touch_[k] = touch;
      touching[count] = static_cast<int>(k - first);
      sep[count] = d;
      count += touch;
    }
    chunk_touching_[ch] = count;
    for (int t = 0; t < count; ++t) {
      const int64_t k = first + touching[t];
      const int i = pair_i_[k], j = pair_j_[k];
      const Vec3 d = sep[t];
      const double ri = p_.radius[i], rj = p_.radius[j];
      const double rs = ri + rj;
      const double dist2 = d.squaredNorm();
      const double dist = std::sqrt(dist2);
      // Coincident centres have no normal: push them apart along x, the higher id towards +x,
      // so that the pair separates the same way whichever of the two owns it.
      const bool flip = pair_flip_[k];
      const Vec3 n = dist2 > 0.0 ? Vec3(d * (1.0 / dist))
                                 : Vec3((flip ? 1.0 : -1.0) * Vec3::UnitX());
      ContactInput c;
      c.n = n;
      c.overlap = rs - dist;
      c.r_eff = pair_r_eff_[k];
      c.m_eff = pair_m_eff_[k];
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
      // The history is kept as seen from the pair's owner i (a build that swaps the owner
      // negates it, carry_pair_history); the rolling part is read only with rolling resistance.
      const bool has_rolling = pp.rolling > 0.0;
      ContactHistory h;
      h.shear = pair_shear_[k];
      if (has_rolling) h.rolling = pair_rolling_[k];
      const ContactOutput o = contact_force(c, pp, dt_, h);
      PairSums& si = sums[i - base];
      PairSums& sj = sums[j - base];
      si.force += o.force;
      si.torque += o.torque_i;
      sj.force -= o.force;
      sj.torque += o.torque_j;
      // (a pair without rolling resistance keeps the capacity 0 its build gave it)
      if (has_rolling) pair_capacity_[k] = o.rolling_capacity;
      if (o.rolling_capacity > 0.0) {
        // cdt: last step's couple (kept in the history, within the present capacity) acts
        // first; pair_rolling corrects it (rolling_static.h)
        h.rolling = cdt_within_capacity(h.rolling, o.rolling_capacity);
        si.torque += h.rolling;
        sj.torque -= h.rolling;
        si.capacity += o.rolling_capacity;
        sj.capacity += o.rolling_capacity;
      }
      pair_shear_[k] = h.shear;
      if (has_rolling) pair_rolling_[k] = h.rolling;
    }
  }
}

void Simulation::particle_forces() {
  const int64_t n = static_cast<int64_t>(p_.size());
  if (w_free_.cols() != n) {
    w_free_.resize(3, n);
    capacity_.resize(n);
  }
  bool any_pair_capacity = false;
  const PairSums zero{Vec3::Zero(), Vec3::Zero(), 0.0};
#pragma omp parallel for schedule(static) reduction(|| : any_pair_capacity)
  for (int64_t i = 0; i < n; ++i) {
    // The walls are visited for some particles only, too sparsely for the hardware to
    // prefetch what they read: the position and the first wall slot of a particle a few ahead.
    if (i + kWallPrefetch < n) {
      __builtin_prefetch(p_.x.col(i + kWallPrefetch).data());
      if (wall_in_use_[i + kWallPrefetch])
        __builtin_prefetch(&wall_slots_[static_cast<size_t>(i + kWallPrefetch) * kWallSlots]);
    }
    Vec3 f = p_.mass[i] * gravity_;
    if (air_.enabled) f += drag_force(air_, p_.v.col(i), p_.radius[i]);
    Vec3 t = Vec3::Zero();
    double pair_capacity = 0.0;
    for (int ch = chunk_first_[i]; ch <= chunk_last_[i]; ++ch) {
      if (i < chunk_lo_[ch] || i >= chunk_hi_[ch]) continue;
      PairSums& s = pair_sums_[chunk_offset_[ch] + (i - chunk_lo_[ch])];
      f += s.force;
      t += s.torque;
      pair_capacity += s.capacity;
      s = zero;
    }
    CdtWallSums walls;
    // A particle with no wall in reach and no wall history has no wall contact (wall_contacts
    // would find none and write nothing): most particles, spared the call.
    // (through copies: f and t stay in registers, where a 16-byte read of them from memory
    // would stall on the 8-byte stores that wrote them)
    if (wall_start_[i] != wall_start_[i + 1] || near_planes_[i] != 0u || wall_in_use_[i]) {
      Vec3 fw = f, tw = t;
      wall_contacts(static_cast<int>(i), fw, tw, walls);
      f = fw;
      t = tw;
    }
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
  sums_zero_ = true;
}

void Simulation::pair_rolling() {
  if (!any_pair_capacity_) return;
  const int nc = static_cast<int>(chunk_lo_.size());
  sums_zero_ = false;
  // Summed per chunk and then per particle in chunk order, as the pair forces.
#pragma omp parallel for schedule(dynamic, 1)
  for (int ch = 0; ch < nc; ++ch) {
    PairSums* sums = pair_sums_.data() + chunk_offset_[ch];
    const int base = chunk_lo_[ch];
    // only touching pairs have a capacity: the others are not visited
    const int64_t first = chunk_start_[ch];
    const int* touching = pair_touching_.data() + first;
    for (int t = 0; t < chunk_touching_[ch]; ++t) {
      const int64_t k = first + touching[t];
      const double capacity = pair_capacity_[k];
      if (capacity <= 0.0) continue;
      const int i = pair_i_[k], j = pair_j_[k];
      // the couple on i (kept as seen from the owner i, see pair_forces)
      Vec3& kept = pair_rolling_[k];
      const Vec3 previous = kept;
      const Vec3 tr = cdt_pair_torque(previous, w_free_.col(i), w_free_.col(j), capacity_[i],
                                      capacity_[j], p_.inv_inertia[i], p_.inv_inertia[j],
                                      capacity, p_.omega.col(i) - p_.omega.col(j), dt_);
      kept = tr;
      sums[i - base].torque += tr - previous;  // the previous couple is already applied
      sums[j - base].torque -= tr - previous;
    }
  }
  const int64_t n = static_cast<int64_t>(p_.size());
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    if (capacity_[i] <= 0.0) continue;
    for (int ch = chunk_first_[i]; ch <= chunk_last_[i]; ++ch) {
      if (i < chunk_lo_[ch] || i >= chunk_hi_[ch]) continue;
      PairSums& s = pair_sums_[chunk_offset_[ch] + (i - chunk_lo_[ch])];
      p_.torque.col(i) += s.torque;
      s.torque.setZero();  // the couples are all this pass wrote
    }
  }
  sums_zero_ = true;
}

}  // namespace dem
