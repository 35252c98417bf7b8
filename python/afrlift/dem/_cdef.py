"""The cffi declarations of dem_core's C ABI.

A copy of the block between the CDEF markers of dem_core/include/dem_core.h (cffi cannot
read the header's preprocessor lines); tests/dem/test_abi.py fails if the two drift apart.
"""

CDEF = """
#define DEM_ABI_VERSION 2

#define DEM_OK 0
#define DEM_ERR_ARGUMENT 1
#define DEM_ERR_STATE 2
#define DEM_ERR_BLOWUP 3
#define DEM_ERR_LOST 4
#define DEM_ERR_IO 5
#define DEM_ERR_MEMORY 6
#define DEM_ERR_INTERNAL 7

#define DEM_ROLLING_CDT 0
#define DEM_ROLLING_EPSD2 1

#define DEM_SEGMENT_LINE 0
#define DEM_SEGMENT_ARC 1

typedef struct dem_sim dem_sim;

int dem_abi_version(void);
const char* dem_last_error(const dem_sim* sim);

int dem_create(double dt, const double* gravity, const double* lo, const double* hi,
               const int* periodic, int threads, dem_sim** out);
int dem_destroy(dem_sim* sim);
int dem_set_skin(dem_sim* sim, double skin);
int dem_set_limits(dem_sim* sim, double max_dt_fraction, double max_speed,
                   double hertz_velocity);
int dem_set_threads(dem_sim* sim, int threads);

int dem_add_material(dem_sim* sim, double young, double poisson, double density,
                     double restitution, double friction, double rolling_friction,
                     int rolling_model, double cohesion, int* out_type);
int dem_set_pair(dem_sim* sim, int type_a, int type_b, double restitution, double friction,
                 double rolling_friction, double cohesion);
int dem_set_tangential_reduce(dem_sim* sim, int enabled);
int dem_set_air(dem_sim* sim, int enabled, double density, double viscosity,
                const double* velocity);

int dem_add_particles(dem_sim* sim, int64_t n, const double* x, const double* radius,
                      const int* type, const double* v, const double* omega, const int* tag,
                      int64_t* out_ids);
int dem_insert_box(dem_sim* sim, const double* lo, const double* hi, int n_radii,
                   const double* radii, const double* fractions, int mass_fractions,
                   double total_mass, int64_t total_count, int type, int tag,
                   const double* v, uint64_t seed, int64_t* out_inserted);
int dem_insert_mesh(dem_sim* sim, int mesh, int n_radii, const double* radii,
                    const double* fractions, int mass_fractions, double total_mass,
                    int64_t total_count, int type, int tag, const double* v, uint64_t seed,
                    int64_t* out_inserted);
int dem_insert_get_report(const dem_sim* sim, int64_t* requested, int64_t* inserted,
                          double* inserted_mass, double* capacity, int* stopped);

int dem_add_mesh(dem_sim* sim, int64_t n_vertices, const double* vertices,
                 int64_t n_triangles, const int* triangles, int type, int* out_mesh);
int dem_add_plane(dem_sim* sim, const double* point, const double* normal, int type,
                  int* out_mesh);
int dem_mesh_set_static(dem_sim* sim, int mesh);
int dem_mesh_set_translation(dem_sim* sim, int mesh, const double* velocity);
int dem_mesh_set_rotation(dem_sim* sim, int mesh, const double* origin, const double* axis,
                          double omega);
int dem_add_belt(dem_sim* sim, int n_segments, const double* segments, const double* origin,
                 const double* u_axis, const double* w_axis, double speed,
                 double acceleration, int* out_belt);
int dem_mesh_set_belt(dem_sim* sim, int mesh, int belt, double s0);
int dem_belt_path_eval(int n_segments, const double* segments, const double* origin,
                       const double* u_axis, const double* w_axis, int64_t n, const double* s,
                       double* position, double* tangent, double* normal, double* length);
int dem_mesh_get_belt_frame(const dem_sim* sim, int mesh, double* s, double* position,
                            double* tangent, double* normal);
int dem_belt_set_speed(dem_sim* sim, int belt, double target_speed);
int dem_belt_get_state(const dem_sim* sim, int belt, double* displacement, double* speed,
                       double* length);
int dem_mesh_get_counts(const dem_sim* sim, int mesh, int64_t* n_vertices,
                        int64_t* n_triangles);
int dem_mesh_get_vertices(const dem_sim* sim, int mesh, int64_t n_vertices, double* out);

int dem_add_sink(dem_sim* sim, const double* lo, const double* hi, int* out_sink);
int dem_sink_get_count(const dem_sim* sim, int sink, int64_t* n_tags);
int dem_sink_get_masses(const dem_sim* sim, int sink, int64_t n_tags, int* tags,
                        double* masses);

int dem_step(dem_sim* sim, int64_t n);
int dem_get_natoms(const dem_sim* sim, int64_t* out);
int dem_get_atoms(const dem_sim* sim, int64_t n, double* x, double* v, double* omega,
                  double* radius, double* mass, int* type, int64_t* id, int* tag);
int dem_get_variable(const dem_sim* sim, const char* name, double* out);
int dem_timestep_limits(const dem_sim* sim, double* rayleigh, double* hertz);
int dem_material_timesteps(double young, double poisson, double density, double radius,
                           double hertz_velocity, double* rayleigh, double* hertz);
int dem_write_vtk(const dem_sim* sim, const char* particles_path, const char* meshes_path);
"""
