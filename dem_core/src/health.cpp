// Health checks of a run: the time step against the Rayleigh and Hertz times, and the scan
// after each drift (finite, not faster than max_speed, inside the domain; sinks; whether the
// neighbour lists must be rebuilt). A failed check stops the run with an error that names the
// particle, the time and what to change.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "checks.h"
#include "error.h"
#include "simulation.h"
#include "timestep.h"

namespace dem {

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

// The rest of the drift scan, after step()'s pass over the particles (simulation.cpp) found
// the largest squared displacement since the build and whether any particle is flagged.
bool Simulation::after_drift(double max_d2, bool flagged) {
  if (flagged) {
    int64_t bad = first_unhealthy();
    // a particle that blew up into a sink is removed with the others, not reported
    std::vector<int> new_index;
    if (remove_sunk_particles(new_index) && bad >= 0) bad = new_index[bad];
    if (bad >= 0) report_unhealthy(bad);
  }
  const double dp = std::sqrt(max_d2);
  return need_rebuild_ || 2.0 * dp > skin_ || dp + max_mesh_displacement() > skin_;
}

}  // namespace dem
