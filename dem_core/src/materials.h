// Materials per type and their mixing per type pair, as LIGGGHTS defines them, so that one
// material file means the same thing in both codes:
//   Y* = 1 / ((1 - nu1^2)/Y1 + (1 - nu2^2)/Y2)
//   G* = 1 / (2(2 - nu1)(1 + nu1)/Y1 + 2(2 - nu2)(1 + nu2)/Y2)
//   beta = ln(e) / sqrt(ln(e)^2 + pi^2)
// Per-pair restitution, friction, rolling friction and cohesion default to the mean of the two
// types' values and can be overridden for a pair.
#pragma once

#include <vector>

namespace dem {

enum class RollingModel { kCdt = 0, kEpsd2 = 1 };

struct Material {
  double young = 0.0;
  double poisson = 0.0;
  double density = 0.0;
  double restitution = 0.5;
  double friction = 0.5;
  double rolling_friction = 0.0;
  RollingModel rolling_model = RollingModel::kCdt;
  double cohesion = 0.0;  // SJKR cohesion energy density [J/m^3]
};

// Everything the contact law needs for one (type, type) pair, built once.
struct PairParams {
  double y_eff = 0.0;      // Y*
  double g_eff = 0.0;      // G*
  double sqrt_st_over_sn = 0.0;  // sqrt(4 G* / Y*): tangential over normal damping
  double beta = 0.0;       // damping ratio from restitution (negative, LIGGGHTS' sign)
  double friction = 0.0;   // Coulomb coefficient
  double rolling = 0.0;    // rolling friction coefficient
  RollingModel rolling_model = RollingModel::kCdt;
  double cohesion = 0.0;   // SJKR energy density
  // LIGGGHTS' `cohesion sjkr tangential_reduce`: off (its default), the Coulomb limit of the
  // tangential force is mu |Fn| with Fn the Hertz force and its damping; on, mu |Fn - k_c A|,
  // the cohesion included (which leaves a contact at its cohesive equilibrium no friction).
  bool tangential_reduce = false;
};

// Validates a material; throws dem::Error naming the bad field.
void validate_material(const Material& m);

double restitution_to_beta(double e);

class MaterialTable {
 public:
  int add(const Material& m);  // returns the new type id
  void set_pair(int a, int b, double restitution, double friction, double rolling,
                double cohesion);  // a negative value keeps the current one
  void set_tangential_reduce(bool on);  // every pair, as LIGGGHTS' pair-style setting
  int size() const { return static_cast<int>(materials_.size()); }
  const Material& material(int t) const { return materials_[t]; }
  const PairParams& pair(int a, int b) const { return pairs_[a * size() + b]; }
  void check_type(int t, const char* what) const;

 private:
  void rebuild_pairs();
  struct Override {
    int a, b;
    double restitution, friction, rolling, cohesion;
  };
  std::vector<Material> materials_;
  std::vector<Override> overrides_;
  std::vector<PairParams> pairs_;
  bool tangential_reduce_ = false;
};

}  // namespace dem
