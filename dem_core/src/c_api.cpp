// The C ABI: every entry point catches everything, stores the message on the handle and
// returns a status code, so a bad argument never takes the caller's process down.
#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <new>
#include <sstream>
#include <string>

#include "dem_core.h"
#include "error.h"
#include "simulation.h"
#include "timestep.h"
#include "vtk_writer.h"

struct dem_sim {
  std::unique_ptr<dem::Simulation> sim;
  std::string last_error;
  // Calls on one handle must not overlap (a step runs for long with the caller's lock, the
  // GIL, released): 0 = idle, 1 = inside a call, 2 = being destroyed. An overlapping call is
  // refused instead of racing on the state.
  std::atomic<int> busy{0};
  dem::InsertReport last_insert;  // of the last dem_insert_box / dem_insert_mesh
};

namespace {

thread_local std::string g_create_error;
// A call refused because its handle was busy cannot write the handle's message (the running
// call owns it); the refusal is kept per thread and dem_last_error(handle) returns it.
thread_local const dem_sim* g_refused = nullptr;
thread_local std::string g_refused_error;

struct BusyGuard {
  std::atomic<int>& flag;
  ~BusyGuard() { flag.store(0); }
};

template <typename F>
int guarded(dem_sim* h, F&& body) {
  // g_* strings are per thread; h->last_error is written only while this call holds h->busy
  // (the guard is released after the catch blocks have run).
  if (!h) {
    g_create_error = "simulation handle is NULL (closed or never created)";
    return DEM_ERR_STATE;
  }
  int idle = 0;
  if (!h->busy.compare_exchange_strong(idle, 1)) {
    g_refused = h;
    g_refused_error = "simulation is in use by another call on the same handle (calls on one "
                      "handle must not overlap: serialise them)";
    return DEM_ERR_STATE;
  }
  g_refused = nullptr;
  BusyGuard release{h->busy};
  try {
    if (!h->sim) {
      h->last_error = "simulation is closed";
      return DEM_ERR_STATE;
    }
    body(*h->sim);
    h->last_error.clear();
    return DEM_OK;
  } catch (const dem::Error& e) {
    h->last_error = e.what();
    return e.code();
  } catch (const std::bad_alloc&) {
    h->last_error = "out of memory";
    return DEM_ERR_MEMORY;
  } catch (const std::exception& e) {
    h->last_error = std::string("internal error: ") + e.what();
    return DEM_ERR_INTERNAL;
  } catch (...) {
    h->last_error = "internal error";
    return DEM_ERR_INTERNAL;
  }
}

template <typename F>
int guarded(const dem_sim* h, F&& body) {
  return guarded(const_cast<dem_sim*>(h), [&](dem::Simulation& s) { body(static_cast<const dem::Simulation&>(s)); });
}

void need(const void* p, const char* name) {
  if (!p) throw dem::argument_error(std::string(name) + " must not be NULL");
}

dem::Vec3 vec(const double* p, const char* name) {
  need(p, name);
  return dem::Vec3(p[0], p[1], p[2]);
}

dem::InsertRequest insert_request(int n_radii, const double* radii, const double* fractions,
                                  int mass_fractions, double total_mass, int64_t total_count,
                                  int type, int tag, const double* v, uint64_t seed) {
  if (n_radii < 1 || n_radii > 1000)
    throw dem::argument_error("n_radii = " + std::to_string(n_radii) + " is invalid: must be in 1..1000");
  need(radii, "radii");
  need(fractions, "fractions");
  dem::InsertRequest r;
  r.radii.assign(radii, radii + n_radii);
  r.fractions.assign(fractions, fractions + n_radii);
  r.mass_fractions = mass_fractions != 0;
  r.total_mass = total_mass;
  r.total_count = total_count;
  r.type = type;
  r.tag = tag;
  if (v) r.velocity = dem::Vec3(v[0], v[1], v[2]);
  r.seed = seed;
  return r;
}

// The entry points that take no handle keep their message per thread (dem_last_error(NULL)).
template <typename F>
int handle_free(F&& body) {
  try {
    body();
    g_create_error.clear();
    return DEM_OK;
  } catch (const dem::Error& e) {
    g_create_error = e.what();
    return e.code();
  } catch (const std::bad_alloc&) {
    g_create_error = "out of memory";
    return DEM_ERR_MEMORY;
  } catch (const std::exception& e) {
    g_create_error = std::string("internal error: ") + e.what();
    return DEM_ERR_INTERNAL;
  } catch (...) {
    g_create_error = "internal error";
    return DEM_ERR_INTERNAL;
  }
}

void put3(double* out, int64_t k, const dem::Vec3& v) {
  for (int d = 0; d < 3; ++d) out[3 * k + d] = v[d];
}

}  // namespace

extern "C" {

int dem_abi_version(void) { return DEM_ABI_VERSION; }

const char* dem_last_error(const dem_sim* sim) {
  if (sim && sim == g_refused) return g_refused_error.c_str();
  return sim ? sim->last_error.c_str() : g_create_error.c_str();
}

int dem_create(double dt, const double* gravity, const double* lo, const double* hi,
               const int* periodic, int threads, dem_sim** out) {
  if (out) *out = nullptr;
  return handle_free([&] {
    need(out, "out");
    std::array<bool, 3> per{false, false, false};
    if (periodic)
      for (int k = 0; k < 3; ++k) per[k] = periodic[k] != 0;
    const dem::Vec3 lo3 = vec(lo, "lo"), hi3 = vec(hi, "hi");
    for (int k = 0; k < 3; ++k)
      if (std::isfinite(lo3[k]) && std::isfinite(hi3[k]) && !std::isfinite(hi3[k] - lo3[k])) {
        std::ostringstream s;
        s << "domain cannot be gridded: hi - lo along axis " << k << " overflows to inf (lo = "
          << lo3[k] << ", hi = " << hi3[k] << "); the domain's lengths must be finite";
        throw dem::argument_error(s.str());
      }
    auto h = std::make_unique<dem_sim>();
    h->sim = std::make_unique<dem::Simulation>(dt, vec(gravity, "gravity"), lo3, hi3, per, threads);
    *out = h.release();
  });
}

int dem_destroy(dem_sim* sim) {
  if (!sim) return DEM_OK;
  int idle = 0;
  if (!sim->busy.compare_exchange_strong(idle, 2)) {
    g_create_error = "dem_destroy: the simulation is in use by another call and was not destroyed; "
                     "destroy it once that call has returned";
    return DEM_ERR_STATE;
  }
  if (g_refused == sim) g_refused = nullptr;
  delete sim;
  return DEM_OK;
}

int dem_set_skin(dem_sim* h, double skin) {
  return guarded(h, [&](dem::Simulation& s) { s.set_skin(skin); });
}

int dem_set_limits(dem_sim* h, double max_dt_fraction, double max_speed, double hertz_velocity) {
  return guarded(h, [&](dem::Simulation& s) { s.set_limits(max_dt_fraction, max_speed, hertz_velocity); });
}

int dem_set_threads(dem_sim* h, int threads) {
  return guarded(h, [&](dem::Simulation& s) { s.set_threads(threads); });
}

int dem_add_material(dem_sim* h, double young, double poisson, double density, double restitution,
                     double friction, double rolling_friction, int rolling_model, double cohesion,
                     int* out_type) {
  return guarded(h, [&](dem::Simulation& s) {
    need(out_type, "out_type");
    if (rolling_model != DEM_ROLLING_CDT && rolling_model != DEM_ROLLING_EPSD2)
      throw dem::argument_error("rolling_model = " + std::to_string(rolling_model) + " is invalid: allowed 0 (cdt), 1 (epsd2)");
    dem::Material m{young, poisson, density, restitution, friction, rolling_friction,
                    static_cast<dem::RollingModel>(rolling_model), cohesion};
    *out_type = s.add_material(m);
  });
}

int dem_set_pair(dem_sim* h, int a, int b, double restitution, double friction,
                 double rolling_friction, double cohesion) {
  return guarded(h, [&](dem::Simulation& s) { s.set_pair(a, b, restitution, friction, rolling_friction, cohesion); });
}

int dem_set_tangential_reduce(dem_sim* h, int enabled) {
  return guarded(h, [&](dem::Simulation& s) {
    if (enabled != 0 && enabled != 1)
      throw dem::argument_error("tangential_reduce = " + std::to_string(enabled) + " is invalid: allowed 0 (off, LIGGGHTS' default) or 1 (on)");
    s.set_tangential_reduce(enabled == 1);
  });
}

int dem_set_air(dem_sim* h, int enabled, double density, double viscosity, const double* velocity) {
  return guarded(h, [&](dem::Simulation& s) {
    dem::Air air;
    air.enabled = enabled != 0;
    air.density = density;
    air.viscosity = viscosity;
    air.velocity = velocity ? dem::Vec3(velocity[0], velocity[1], velocity[2]) : dem::Vec3::Zero();
    s.set_air(air);
  });
}

int dem_add_particles(dem_sim* h, int64_t n, const double* x, const double* radius, const int* type,
                      const double* v, const double* omega, const int* tag, int64_t* out_ids) {
  return guarded(h, [&](dem::Simulation& s) {
    const std::vector<int64_t> ids = s.add_particles(n, x, radius, type, v, omega, tag);
    if (out_ids) std::memcpy(out_ids, ids.data(), ids.size() * sizeof(int64_t));
  });
}

int dem_insert_box(dem_sim* h, const double* lo, const double* hi, int n_radii, const double* radii,
                   const double* fractions, int mass_fractions, double total_mass,
                   int64_t total_count, int type, int tag, const double* v, uint64_t seed,
                   int64_t* out_inserted) {
  return guarded(h, [&](dem::Simulation& s) {
    need(out_inserted, "out_inserted");
    h->last_insert = dem::InsertReport{};
    h->last_insert = s.insert_box(vec(lo, "lo"), vec(hi, "hi"),
                                  insert_request(n_radii, radii, fractions, mass_fractions, total_mass, total_count, type, tag, v, seed));
    *out_inserted = h->last_insert.inserted;
  });
}

int dem_insert_mesh(dem_sim* h, int mesh, int n_radii, const double* radii, const double* fractions,
                    int mass_fractions, double total_mass, int64_t total_count, int type, int tag,
                    const double* v, uint64_t seed, int64_t* out_inserted) {
  return guarded(h, [&](dem::Simulation& s) {
    need(out_inserted, "out_inserted");
    h->last_insert = dem::InsertReport{};
    h->last_insert = s.insert_mesh(mesh, insert_request(n_radii, radii, fractions, mass_fractions, total_mass, total_count, type, tag, v, seed));
    *out_inserted = h->last_insert.inserted;
  });
}

int dem_insert_get_report(const dem_sim* h, int64_t* requested, int64_t* inserted,
                          double* inserted_mass, double* capacity, int* stopped) {
  return guarded(h, [&](const dem::Simulation&) {
    const dem::InsertReport& r = h->last_insert;
    if (requested) *requested = r.requested;
    if (inserted) *inserted = r.inserted;
    if (inserted_mass) *inserted_mass = r.inserted_mass;
    if (capacity) *capacity = r.capacity;
    if (stopped) *stopped = r.stopped ? 1 : 0;
  });
}

int dem_add_mesh(dem_sim* h, int64_t nv, const double* vertices, int64_t nt, const int* triangles,
                 int type, int* out_mesh) {
  return guarded(h, [&](dem::Simulation& s) {
    need(out_mesh, "out_mesh");
    *out_mesh = s.add_mesh(nv, vertices, nt, triangles, type);
  });
}

int dem_add_plane(dem_sim* h, const double* point, const double* normal, int type, int* out_mesh) {
  return guarded(h, [&](dem::Simulation& s) {
    need(out_mesh, "out_mesh");
    *out_mesh = s.add_plane(vec(point, "point"), vec(normal, "normal"), type);
  });
}

int dem_mesh_set_static(dem_sim* h, int mesh) {
  return guarded(h, [&](dem::Simulation& s) { s.set_motion(mesh, dem::Motion{}); });
}

int dem_mesh_set_translation(dem_sim* h, int mesh, const double* velocity) {
  return guarded(h, [&](dem::Simulation& s) {
    dem::Motion m;
    m.kind = dem::MotionKind::kTranslation;
    m.velocity = vec(velocity, "velocity");
    s.set_motion(mesh, m);
  });
}

int dem_mesh_set_rotation(dem_sim* h, int mesh, const double* origin, const double* axis, double omega) {
  return guarded(h, [&](dem::Simulation& s) {
    dem::Motion m;
    m.kind = dem::MotionKind::kRotation;
    m.origin = vec(origin, "origin");
    m.axis = vec(axis, "axis");
    m.omega = omega;
    s.set_motion(mesh, m);
  });
}

int dem_add_belt(dem_sim* h, int n_segments, const double* segments, const double* origin,
                 const double* u_axis, const double* w_axis, double speed, double acceleration,
                 int* out_belt) {
  return guarded(h, [&](dem::Simulation& s) {
    need(out_belt, "out_belt");
    dem::BeltPath path(n_segments, segments, vec(origin, "origin"), vec(u_axis, "u_axis"), vec(w_axis, "w_axis"));
    *out_belt = s.add_belt(path, speed, acceleration);
  });
}

int dem_belt_path_eval(int n_segments, const double* segments, const double* origin,
                       const double* u_axis, const double* w_axis, int64_t n, const double* s,
                       double* position, double* tangent, double* normal, double* length) {
  return handle_free([&] {
    const dem::BeltPath path(n_segments, segments, vec(origin, "origin"), vec(u_axis, "u_axis"),
                             vec(w_axis, "w_axis"));
    if (length) *length = path.length();
    if (n < 0) throw dem::argument_error("n = " + std::to_string(n) + " is invalid: must be >= 0");
    if (n == 0) return;
    need(s, "s");
    for (int64_t k = 0; k < n; ++k)
      if (!std::isfinite(s[k])) {
        std::ostringstream m;
        m << "s[" << k << "] = " << s[k] << " is invalid: an arc length must be finite (m)";
        throw dem::argument_error(m.str());
      }
    need(position, "position");
    need(tangent, "tangent");
    need(normal, "normal");
    for (int64_t k = 0; k < n; ++k) {
      const dem::PathPoint p = path.at(s[k]);
      put3(position, k, p.position);
      put3(tangent, k, p.tangent);
      put3(normal, k, path.side(p));
    }
  });
}

int dem_mesh_get_belt_frame(const dem_sim* h, int mesh, double* s, double* position,
                            double* tangent, double* normal) {
  return guarded(h, [&](const dem::Simulation& sim) {
    const dem::Mesh& m = sim.mesh(mesh);
    if (m.motion.kind != dem::MotionKind::kBelt)
      throw dem::argument_error("mesh = " + std::to_string(mesh) + " does not ride a belt (its motion is not a belt motion)");
    need(position, "position");
    need(tangent, "tangent");
    need(normal, "normal");
    const dem::Belt& b = sim.belt(m.motion.belt);
    // the arc length pose_at() moves the mesh's attachment point to
    const double arc = m.motion.s0 + b.displacement - m.motion.belt_d0;
    const dem::PathPoint p = b.path.at(arc);
    if (s) *s = arc;
    put3(position, 0, p.position);
    put3(tangent, 0, p.tangent);
    put3(normal, 0, b.path.side(p));
  });
}

int dem_material_timesteps(double young, double poisson, double density, double radius,
                           double hertz_velocity, double* rayleigh, double* hertz) {
  return handle_free([&] {
    dem::Material m;
    m.young = young;
    m.poisson = poisson;
    m.density = density;
    dem::validate_material(m);
    if (!(std::isfinite(radius) && radius > 0.0)) {
      std::ostringstream e;
      e << "radius = " << radius << " is invalid: must be a finite radius > 0 m";
      throw dem::argument_error(e.str());
    }
    if (!(std::isfinite(hertz_velocity) && hertz_velocity > 0.0)) {
      std::ostringstream e;
      e << "hertz_velocity = " << hertz_velocity << " is invalid: must be > 0 m/s";
      throw dem::argument_error(e.str());
    }
    need(rayleigh, "rayleigh");
    need(hertz, "hertz");
    *rayleigh = dem::rayleigh_time(m, radius);
    *hertz = dem::hertz_time(m, radius, hertz_velocity);
  });
}

int dem_mesh_set_belt(dem_sim* h, int mesh, int belt, double s0) {
  return guarded(h, [&](dem::Simulation& s) { s.attach_to_belt(mesh, belt, s0); });
}

int dem_belt_set_speed(dem_sim* h, int belt, double target_speed) {
  return guarded(h, [&](dem::Simulation& s) { s.set_belt_speed(belt, target_speed); });
}

int dem_belt_get_state(const dem_sim* h, int belt, double* displacement, double* speed, double* length) {
  return guarded(h, [&](const dem::Simulation& s) {
    const dem::Belt& b = s.belt(belt);
    if (displacement) *displacement = b.displacement;
    if (speed) *speed = b.speed;
    if (length) *length = b.path.length();
  });
}

int dem_mesh_get_counts(const dem_sim* h, int mesh, int64_t* n_vertices, int64_t* n_triangles) {
  return guarded(h, [&](const dem::Simulation& s) {
    const dem::Mesh& m = s.mesh(mesh);
    if (n_vertices) *n_vertices = m.vertices.cols();
    if (n_triangles) *n_triangles = static_cast<int64_t>(m.triangles.size());
  });
}

int dem_mesh_get_vertices(const dem_sim* h, int mesh, int64_t n_vertices, double* out) {
  return guarded(h, [&](const dem::Simulation& s) {
    const dem::Mesh& m = s.mesh(mesh);
    need(out, "out");
    if (n_vertices != m.vertices.cols())
      throw dem::argument_error("n_vertices = " + std::to_string(n_vertices) + " does not match the mesh's " + std::to_string(m.vertices.cols()) + " vertices");
    std::memcpy(out, m.vertices.data(), sizeof(double) * 3 * n_vertices);
  });
}

int dem_add_sink(dem_sim* h, const double* lo, const double* hi, int* out_sink) {
  return guarded(h, [&](dem::Simulation& s) {
    need(out_sink, "out_sink");
    *out_sink = s.add_sink(vec(lo, "lo"), vec(hi, "hi"));
  });
}

int dem_sink_get_count(const dem_sim* h, int sink, int64_t* n_tags) {
  return guarded(h, [&](const dem::Simulation& s) {
    need(n_tags, "n_tags");
    *n_tags = static_cast<int64_t>(s.sink(sink).mass_by_tag.size());
  });
}

int dem_sink_get_masses(const dem_sim* h, int sink, int64_t n_tags, int* tags, double* masses) {
  return guarded(h, [&](const dem::Simulation& s) {
    const dem::Sink& k = s.sink(sink);
    if (n_tags != static_cast<int64_t>(k.mass_by_tag.size()))
      throw dem::argument_error("n_tags = " + std::to_string(n_tags) + " does not match the sink's " + std::to_string(k.mass_by_tag.size()) + " tags");
    need(tags, "tags");
    need(masses, "masses");
    int64_t q = 0;
    for (const auto& kv : k.mass_by_tag) {
      tags[q] = kv.first;
      masses[q] = kv.second;
      ++q;
    }
  });
}

int dem_step(dem_sim* h, int64_t n) {
  return guarded(h, [&](dem::Simulation& s) { s.step(n); });
}

int dem_get_natoms(const dem_sim* h, int64_t* out) {
  return guarded(h, [&](const dem::Simulation& s) {
    need(out, "out");
    *out = static_cast<int64_t>(s.particles().size());
  });
}

int dem_get_atoms(const dem_sim* h, int64_t n, double* x, double* v, double* omega, double* radius,
                  double* mass, int* type, int64_t* id, int* tag) {
  return guarded(h, [&](const dem::Simulation& s) {
    const dem::Particles& p = s.particles();
    if (n != static_cast<int64_t>(p.size()))
      throw dem::argument_error("n = " + std::to_string(n) + " does not match natoms = " + std::to_string(p.size()));
    const size_t bytes3 = sizeof(double) * 3 * n;
    if (x) std::memcpy(x, p.x.data(), bytes3);
    if (v) std::memcpy(v, p.v.data(), bytes3);
    if (omega) std::memcpy(omega, p.omega.data(), bytes3);
    if (radius) std::memcpy(radius, p.radius.data(), sizeof(double) * n);
    if (mass) std::memcpy(mass, p.mass.data(), sizeof(double) * n);
    if (type) std::memcpy(type, p.type.data(), sizeof(int) * n);
    if (id) std::memcpy(id, p.id.data(), sizeof(int64_t) * n);
    if (tag) std::memcpy(tag, p.tag.data(), sizeof(int) * n);
  });
}

int dem_get_variable(const dem_sim* h, const char* name, double* out) {
  return guarded(h, [&](const dem::Simulation& s) {
    need(name, "name");
    need(out, "out");
    *out = s.variable(name);
  });
}

int dem_timestep_limits(const dem_sim* h, double* rayleigh, double* hertz) {
  return guarded(h, [&](const dem::Simulation& s) {
    need(rayleigh, "rayleigh");
    need(hertz, "hertz");
    s.timestep_limits(rayleigh, hertz);
  });
}

int dem_write_vtk(const dem_sim* h, const char* particles_path, const char* meshes_path) {
  return guarded(h, [&](const dem::Simulation& s) {
    if (particles_path) dem::write_particles_vtk(s, particles_path);
    if (meshes_path) dem::write_meshes_vtk(s, meshes_path);
  });
}

}  // extern "C"
