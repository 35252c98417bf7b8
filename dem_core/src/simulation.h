// The simulation: owns every piece of state (particles, materials, walls, belts, sinks, contact
// lists). No globals: dt, gravity, the domain and the thread count are given to it.
//
// One step (velocity Verlet, as LIGGGHTS' nve/sphere):
//   half kick (v, w) -> drift x -> advance belts and wall poses -> checks and sinks ->
//   neighbour rebuild when something moved more than the skin allows -> forces -> half kick.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "air_drag.h"
#include "checks.h"
#include "contact_law.h"
#include "insertion.h"
#include "kinematics.h"
#include "materials.h"
#include "mesh.h"
#include "neighbour_grid.h"
#include "particles.h"
#include "rolling_static.h"
#include "sinks.h"
#include "wall_contacts.h"

namespace dem {

struct InsertRequest {
  std::vector<double> radii;
  std::vector<double> fractions;
  bool mass_fractions = true;
  double total_mass = 0.0;    // > 0: insert this mass
  int64_t total_count = 0;    // otherwise this many particles
  int type = 0;
  int tag = 0;
  Vec3 velocity = Vec3::Zero();
  uint64_t seed = 0;
};

class Simulation {
 public:
  Simulation(double dt, const Vec3& gravity, const Vec3& lo, const Vec3& hi,
             const std::array<bool, 3>& periodic, int threads);

  // --- set-up -------------------------------------------------------------------------
  void set_skin(double skin);
  void set_limits(double max_dt_fraction, double max_speed, double hertz_velocity);
  void set_threads(int threads);
  int add_material(const Material& m) { return materials_.add(m); }
  void set_pair(int a, int b, double e, double mu, double mur, double coh) {
    materials_.set_pair(a, b, e, mu, mur, coh);
  }
  void set_tangential_reduce(bool on) { materials_.set_tangential_reduce(on); }
  void set_air(const Air& air);
  std::vector<int64_t> add_particles(int64_t n, const double* x, const double* radius,
                                     const int* type, const double* v, const double* omega,
                                     const int* tag);
  InsertReport insert_box(const Vec3& lo, const Vec3& hi, const InsertRequest& req);
  InsertReport insert_mesh(int mesh, const InsertRequest& req);
  int add_mesh(int64_t nv, const double* vertices, int64_t nt, const int* triangles, int type);
  int add_plane(const Vec3& point, const Vec3& normal, int type);
  void set_motion(int mesh, const Motion& m);
  int add_belt(const BeltPath& path, double speed, double acceleration);
  void attach_to_belt(int mesh, int belt, double s0);
  void set_belt_speed(int belt, double target);
  const Belt& belt(int b) const;
  int add_sink(const Vec3& lo, const Vec3& hi);

  // --- running ------------------------------------------------------------------------
  void step(int64_t n);

  // --- reading ------------------------------------------------------------------------
  const Particles& particles() const { return p_; }
  const Mesh& mesh(int m) const;
  int mesh_count() const { return static_cast<int>(meshes_.size()); }
  const Sink& sink(int s) const;
  double variable(const std::string& name) const;
  void timestep_limits(double* rayleigh, double* hertz) const;
  double time() const { return time_; }

 private:
  void check_mesh(int m, const char* what) const;
  void check_timestep() const;
  void setup_grid();
  void rebuild();
  void wrap_periodic();
  void reorder_wall_slots(const std::vector<int>& order);
  struct OldPairs {  // the pair list of the last build, taken over by rebuild
    std::vector<int> i, j;
    std::vector<uint8_t> touch;
    std::vector<Vec3> shear, rolling;
  };
  void carry_pair_history(const std::vector<int>& order, const OldPairs& old);
  void plan_pair_chunks();
  void pair_constants();
  void bin_walls(bool statics);  // the walls in reach of each particle (statics: re-bin them)
  void add_triangles(size_t mesh, std::vector<std::array<Vec3, 3>>& corners, std::vector<int>& ids);
  void bin_static_triangles();
  void collect_moving_triangles();
  void walls_in_reach_of(int64_t i, std::vector<int>& out) const;
  void list_walls_in_reach();
  void mark_near_planes();
  double max_mesh_displacement() const;  // largest vertex move of a moving mesh since the build
  // The drift scan's checks and sinks, given the largest squared displacement since the build
  // and whether a particle is flagged (in a sink, lost or blown up); true when a rebuild is due.
  bool after_drift(double max_d2, bool flagged);
  // Removes the particles inside sinks, counting their mass; false if there were none, else
  // new_index maps old particle indices to new ones (-1: removed).
  bool remove_sunk_particles(std::vector<int>& new_index);
  // finite, not faster than max_speed, and inside the domain along every non-periodic axis
  bool healthy(const Vec3& x, const Vec3& v) const {  // inline: the drift scan's inner loop
    // One comparison per test: v.v <= max_speed^2 is false for a non-finite v (NaN compares
    // false, an infinity squares to one), and lo <= x <= hi for a non-finite x.
    bool ok = v.squaredNorm() <= max_speed_ * max_speed_;
    for (int k = 0; k < 3; ++k) ok &= x[k] >= healthy_lo_[k] && x[k] <= healthy_hi_[k];
    return ok;
  }
  int64_t first_unhealthy() const;  // the lowest-id particle that is not healthy, or -1
  [[noreturn]] void report_unhealthy(int64_t i) const;  // throws the error that says why
  void compute_forces();
  void pair_forces();
  void particle_forces();  // pair sums, walls, gravity, drag; cdt rolling against walls
  void pair_rolling();     // cdt rolling of the pair contacts (needs particle_forces' torques)
  // The walls particle i touches (triangles, then planes); returns how many.
  int wall_candidates(int i, WallCandidate* cand) const;
  // Adds particle i's wall contacts; their cdt rolling goes to the wall accumulators.
  void wall_contacts(int i, Vec3& force, Vec3& torque, CdtWallSums& rolling);
  void update_walls();
  InsertReport insert(const InsertRequest& req, const Vec3& lo, const Vec3& hi,
                      int inside_mesh);

  // configuration
  double dt_;
  Vec3 gravity_;
  Vec3 lo_, hi_;
  std::array<bool, 3> periodic_;
  // healthy()'s bounds: the domain along a non-periodic axis; along a periodic one
  // -DBL_MAX..DBL_MAX, between which exactly the finite numbers lie (isfinite without a branch)
  std::array<double, 3> healthy_lo_, healthy_hi_;
  int threads_;
  double skin_ = -1.0;  // < 0: derived from the smallest radius at the first step
  double max_dt_fraction_ = 0.3;
  double max_speed_ = 100.0;
  double hertz_velocity_ = 2.0;
  Air air_;
  MaterialTable materials_;

  // state
  Particles p_;
  int64_t next_id_ = 1;
  double time_ = 0.0;
  int64_t steps_ = 0;
  int64_t builds_ = 0;
  std::vector<Mesh> meshes_;
  std::vector<Belt> belts_;
  std::vector<Sink> sinks_;

  // neighbour structures
  CellGrid grid_;
  bool grid_ready_ = false;
  bool need_rebuild_ = true;
  bool statics_dirty_ = true;
  double grid_rmin_ = 0.0, grid_rmax_ = 0.0;
  CellIndex cells_;
  std::vector<int> cell_of_;
  std::vector<int> pair_i_, pair_j_;
  PairBlocks pair_blocks_;                 // build_pairs' buffers, reused between builds
  // The contact history per pair, its two parts apart: a contact without rolling resistance
  // reads and writes only the shear's 24 bytes.
  std::vector<Vec3> pair_shear_, pair_rolling_;
  std::vector<uint8_t> pair_touch_;         // per pair: touching at the last force pass
  // Pair contacts are summed per particle straight from the pair loop (Newton's third law, as
  // LIGGGHTS and LAMMPS' USER-OMP do), into one buffer per chunk of the pair list. A chunk's
  // buffer spans only the particles its pairs touch (particles are sorted by cell, so that is
  // about n / chunks plus a layer of cells), and particle i adds the buffers that hold it in
  // chunk order. There are kPairChunks chunks for 1 to kPairChunks threads (more threads get one
  // chunk each), so 1 to kPairChunks threads give the same bits; no per-pair record, no gather.
  struct PairSums {
    Vec3 force, torque;
    double capacity;  // sum of the cdt capacities of the particle's pair contacts
  };
  static constexpr int kPairChunks = 8;
  // Zero between force passes: whoever reads a particle's sums clears them (its lines are in the
  // cache then), so the pair loops need no pass of their own to clear them. A force pass that
  // stopped half-way (an exception) leaves sums_zero_ false and the next one clears them all.
  std::vector<PairSums> pair_sums_;
  bool sums_zero_ = true;
  std::vector<int64_t> chunk_start_;       // chunk c holds pairs [chunk_start_[c], chunk_start_[c+1])
  std::vector<int> chunk_lo_, chunk_hi_;   // ... and touches particles [chunk_lo_[c], chunk_hi_[c])
  std::vector<int64_t> chunk_offset_;      // ... whose sums start at pair_sums_[chunk_offset_[c]]
  // per particle: the first and last chunk whose range holds it (none: first > last), so that
  // adding a particle's sums visits those chunks only, still in chunk order
  std::vector<int> chunk_first_, chunk_last_;
  // cdt rolling (rolling_static.h): each pair's capacity at the last force pass (0: apart or
  // not cdt), and per particle the angular velocity its other torques would give after a step
  // and the capacity of all its cdt contacts.
  std::vector<double> pair_capacity_;
  // per pair, fixed between builds (pair_constants): R*, m*, and whether i has the higher id
  // (which way coincident centres are pushed apart)
  std::vector<double> pair_r_eff_, pair_m_eff_;
  std::vector<uint8_t> pair_flip_;
  std::vector<std::vector<Vec3>> separation_by_thread_;  // the touching pairs' separations (pair_forces)
  int64_t longest_chunk_ = 0;  // pairs in the longest chunk
  // per chunk, the offsets of its touching pairs at the last force pass, and how many
  std::vector<int> pair_touching_, chunk_touching_;
  bool any_pair_capacity_ = false;
  Vec3Array w_free_;
  std::vector<double> capacity_;
  std::vector<TriangleRef> tri_refs_;      // global triangle id -> (mesh, tri)
  CellIndex static_bins_;                  // static triangles by cell (rebuilt when they change)
  // Triangles within reach (r + skin) of each particle at the last build, static and moving
  // (CSR; a particle moves at most skin / 2 before the next build): the force pass tests only
  // these, not its cell's bin, so particles a layer above a floor test nothing.
  std::vector<int> wall_start_, wall_items_;
  std::vector<std::vector<int>> wall_items_by_thread_;
  std::vector<std::array<Vec3, 3>> moving_corners_;  // moving triangles at the last build
  // the static triangles' corners by global id, side by side: a wall test reads one record
  // instead of a triangle's three vertex indices and then three vertices
  std::vector<std::array<Vec3, 3>> static_corners_;
  std::vector<int> moving_ids_;            // ... their global triangle ids, from first_moving_id_
  int first_moving_id_ = 0;
  CellIndex moving_bins_;                  // ... by occupied cell
  std::vector<int> planes_;
  std::vector<uint32_t> near_planes_;      // per particle: bit k set if plane k may touch it
  std::vector<Vec3Array> mesh_at_build_;
  std::vector<WallSlot> wall_slots_;       // kWallSlots per particle
  // per particle: how many of its slots are in use, the first ones (the others are empty)
  std::vector<uint8_t> wall_in_use_;
  // The arrays reorder_wall_slots fills at the next build (the last build's, swapped out), kept
  // so that a build neither allocates nor clears them whole. Same invariant as the live ones:
  // the slots of a particle past its count in use are empty.
  std::vector<WallSlot> spare_wall_slots_;
  std::vector<uint8_t> spare_wall_in_use_;
  OldPairs old_pairs_;  // the pair list before the last build: its buffers serve the next one
};

}  // namespace dem
