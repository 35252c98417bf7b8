// Sinks: boxes that remove the particles whose centres enter them, counting their mass per
// tag; the removal compacts every per-particle and per-pair array (history kept by id).
#include <vector>

#include "checks.h"
#include "error.h"
#include "simulation.h"

namespace dem {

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

bool Simulation::remove_sunk_particles(std::vector<int>& new_index) {
  const int64_t n = static_cast<int64_t>(p_.size());
  bool any_sink = false;
  for (int64_t i = 0; i < n; ++i)
    for (const Sink& s : sinks_) any_sink |= s.contains(p_.x.col(i));
  if (!any_sink) return false;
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
  // Pair indices are stale once particles are removed: renumbered here, so that the rebuild
  // finds each pair's history (carry_pair_history).
  new_index.assign(n, -1);
  int64_t next = 0;
  for (int64_t i = 0; i < n; ++i)
    if (!gone[i]) new_index[i] = static_cast<int>(next++);
  std::vector<int> pi, pj;
  std::vector<Vec3> ps, pr;
  std::vector<uint8_t> pt;
  for (size_t k = 0; k < pair_i_.size(); ++k) {
    const int a = new_index[pair_i_[k]], b = new_index[pair_j_[k]];
    if (a < 0 || b < 0) continue;
    pi.push_back(a);
    pj.push_back(b);
    ps.push_back(pair_shear_[k]);
    pr.push_back(pair_rolling_[k]);
    pt.push_back(pair_touch_[k]);  // the rebuild carries the history of touching pairs only
  }
  p_.remove(gone);
  pair_i_.swap(pi);
  pair_j_.swap(pj);
  pair_shear_.swap(ps);
  pair_rolling_.swap(pr);
  pair_touch_.swap(pt);
  need_rebuild_ = true;
  return true;
}

}  // namespace dem
