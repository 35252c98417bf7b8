// The simulation's construction and set-up, its particles, the step loop and its global
// variables. The other concerns of the Simulation class live beside it, one per file:
// walls.cpp (meshes, planes, motions, belts), sinks.cpp, health.cpp (time-step limits, the
// drift scan), neighbour_list.cpp, wall_binning.cpp, pair_forces.cpp, wall_forces.cpp and
// insertion.cpp.
#include "simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "checks.h"
#include "error.h"

namespace dem {

Simulation::Simulation(double dt, const Vec3& gravity, const Vec3& lo, const Vec3& hi,
                       const std::array<bool, 3>& periodic, int threads)
    : dt_(dt), gravity_(gravity), lo_(lo), hi_(hi), periodic_(periodic), threads_(1) {
  if (!(std::isfinite(dt) && dt > 0.0))
    throw argument_error("dt = " + std::to_string(dt) + " is invalid: must be a finite time step > 0 s");
  if (!finite3(gravity)) throw argument_error("gravity must be three finite numbers, got " + vec_str(gravity));
  if (!finite3(lo) || !finite3(hi) || !((hi - lo).array() > 0.0).all())
    throw argument_error("domain must satisfy lo < hi on every axis, got lo = " + vec_str(lo) + ", hi = " + vec_str(hi));
  for (int k = 0; k < 3; ++k) {
    healthy_lo_[k] = periodic_[k] ? -std::numeric_limits<double>::max() : lo_[k];
    healthy_hi_[k] = periodic_[k] ? std::numeric_limits<double>::max() : hi_[k];
  }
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

void Simulation::update_walls() {
  for (Belt& b : belts_) b.advance(dt_);
  for (Mesh& m : meshes_) m.update(time_, belts_);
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
    // The last step's closing half kick (deferred, except after the call's last step), this
    // step's half kick and drift, and the particle part of the drift scan, in one pass over
    // the particles: the same operations in the same order as separate passes, so the same
    // bits, with one loop (and one barrier) instead of three.
    const bool closing_kick = s > 0;
    const int64_t np = static_cast<int64_t>(p_.size());
    // Raw arrays: the compiler keeps each particle's values in registers (through Eigen's
    // columns it reloads them after every store, not knowing the arrays apart).
    double* __restrict xs = p_.x.data();
    double* __restrict vs = p_.v.data();
    double* __restrict ws = p_.omega.data();
    const double* __restrict fs = p_.force.data();
    const double* __restrict ts = p_.torque.data();
    const double* __restrict x0 = p_.x_at_build.data();
    const double* __restrict inv_m = p_.inv_mass.data();
    const double* __restrict inv_i = p_.inv_inertia.data();
    const double dt = dt_;
    double max_d2 = 0.0;
    int flagged = 0;  // some particle is in a sink, lost or blown up: found again after the pass
#pragma omp parallel for schedule(static) reduction(max : max_d2) reduction(| : flagged)
    for (int64_t i = 0; i < np; ++i) {
      double* x = xs + 3 * i;
      double* v = vs + 3 * i;
      double* w = ws + 3 * i;
      const double* f = fs + 3 * i;
      const double* t = ts + 3 * i;
      // v += (dt/2 / m) f and w += (dt/2 / I) t, component by component as Eigen evaluates them
      // The new values are kept in registers for the checks below: read back from memory
      // they would wait on a store-forwarding stall (a 16-byte load of two 8-byte stores).
      const double kv = half * inv_m[i], kw = half * inv_i[i];
      Vec3 vi(v[0], v[1], v[2]), wi(w[0], w[1], w[2]), xi(x[0], x[1], x[2]);
      if (closing_kick) {
        for (int k = 0; k < 3; ++k) vi[k] += kv * f[k];
        for (int k = 0; k < 3; ++k) wi[k] += kw * t[k];
      }
      for (int k = 0; k < 3; ++k) vi[k] += kv * f[k];
      for (int k = 0; k < 3; ++k) wi[k] += kw * t[k];
      for (int k = 0; k < 3; ++k) xi[k] += dt * vi[k];
      for (int k = 0; k < 3; ++k) {
        v[k] = vi[k];
        w[k] = wi[k];
        x[k] = xi[k];
      }
      bool in_sink = false;
      for (const Sink& sk : sinks_) in_sink |= sk.contains(xi);
      flagged |= static_cast<int>(!healthy(xi, vi) || in_sink);
      max_d2 = std::max(max_d2, (xi - Vec3(x0[3 * i], x0[3 * i + 1], x0[3 * i + 2])).squaredNorm());
    }
    time_ += dt_;
    ++steps_;
    update_walls();
    if (after_drift(max_d2, flagged != 0)) rebuild();
    compute_forces();
  }
  const int64_t np2 = static_cast<int64_t>(p_.size());
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < np2; ++i) {
    p_.v.col(i) += half * p_.inv_mass[i] * p_.force.col(i);
    p_.omega.col(i) += half * p_.inv_inertia[i] * p_.torque.col(i);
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
