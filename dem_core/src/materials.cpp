#include "materials.h"

#include <cmath>
#include <sstream>
#include <string>

#include "error.h"
#include "vec.h"

namespace dem {

namespace {

void require(bool ok, const char* name, double value, const char* allowed) {
  if (!ok) {
    std::ostringstream s;
    s << "material " << name << " = " << value << " is invalid: must be " << allowed;
    throw argument_error(s.str());
  }
}

PairParams mix(const Material& a, const Material& b, double e, double mu, double mur,
               double coh) {
  PairParams p;
  p.y_eff = 1.0 / ((1.0 - a.poisson * a.poisson) / a.young +
                   (1.0 - b.poisson * b.poisson) / b.young);
  p.g_eff = 1.0 / (2.0 * (2.0 - a.poisson) * (1.0 + a.poisson) / a.young +
                   2.0 * (2.0 - b.poisson) * (1.0 + b.poisson) / b.young);
  p.sqrt_st_over_sn = std::sqrt(4.0 * p.g_eff / p.y_eff);
  p.beta = restitution_to_beta(e);
  p.friction = mu;
  p.rolling = mur;
  // Rolling model of a pair: epsd2 if either type asks for it (a spring needs both sides).
  p.rolling_model = (a.rolling_model == RollingModel::kEpsd2 || b.rolling_model == RollingModel::kEpsd2)
                        ? RollingModel::kEpsd2
                        : RollingModel::kCdt;
  p.cohesion = coh;
  return p;
}

}  // namespace

double restitution_to_beta(double e) {
  const double l = std::log(e);
  return l / std::sqrt(l * l + kPi * kPi);
}

void validate_material(const Material& m) {
  require(std::isfinite(m.young) && m.young > 0.0, "young", m.young, "> 0 Pa");
  require(std::isfinite(m.poisson) && m.poisson > -1.0 && m.poisson < 0.5, "poisson", m.poisson,
          "in (-1, 0.5)");
  require(std::isfinite(m.density) && m.density > 0.0, "density", m.density, "> 0 kg/m^3");
  require(std::isfinite(m.restitution) && m.restitution > 0.0 && m.restitution <= 1.0,
          "restitution", m.restitution, "in (0, 1]");
  require(std::isfinite(m.friction) && m.friction >= 0.0, "friction", m.friction, ">= 0");
  require(std::isfinite(m.rolling_friction) && m.rolling_friction >= 0.0, "rolling_friction",
          m.rolling_friction, ">= 0");
  require(std::isfinite(m.cohesion) && m.cohesion >= 0.0, "cohesion", m.cohesion, ">= 0 J/m^3");
}

int MaterialTable::add(const Material& m) {
  validate_material(m);
  materials_.push_back(m);
  rebuild_pairs();
  return size() - 1;
}

void MaterialTable::check_type(int t, const char* what) const {
  if (t < 0 || t >= size()) {
    std::ostringstream s;
    s << what << " = " << t << " is not a material type: " << size()
      << " materials are defined (ids 0.." << size() - 1 << ")";
    throw argument_error(s.str());
  }
}

void MaterialTable::set_pair(int a, int b, double restitution, double friction, double rolling,
                             double cohesion) {
  check_type(a, "type_a");
  check_type(b, "type_b");
  if (restitution >= 0.0)
    require(restitution > 0.0 && restitution <= 1.0, "pair restitution", restitution, "in (0, 1]");
  if (!std::isfinite(restitution) || !std::isfinite(friction) || !std::isfinite(rolling) ||
      !std::isfinite(cohesion))
    throw argument_error("pair coefficients must be finite numbers");
  overrides_.push_back({a, b, restitution, friction, rolling, cohesion});
  rebuild_pairs();
}

void MaterialTable::set_tangential_reduce(bool on) {
  tangential_reduce_ = on;
  rebuild_pairs();
}

void MaterialTable::rebuild_pairs() {
  const int n = size();
  pairs_.assign(static_cast<size_t>(n) * n, PairParams{});
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const Material& ma = materials_[a];
      const Material& mb = materials_[b];
      double e = 0.5 * (ma.restitution + mb.restitution);
      double mu = 0.5 * (ma.friction + mb.friction);
      double mur = 0.5 * (ma.rolling_friction + mb.rolling_friction);
      double coh = 0.5 * (ma.cohesion + mb.cohesion);
      for (const Override& o : overrides_) {
        if ((o.a == a && o.b == b) || (o.a == b && o.b == a)) {
          if (o.restitution >= 0.0) e = o.restitution;
          if (o.friction >= 0.0) mu = o.friction;
          if (o.rolling >= 0.0) mur = o.rolling;
          if (o.cohesion >= 0.0) coh = o.cohesion;
        }
      }
      pairs_[a * n + b] = mix(ma, mb, e, mu, mur, coh);
      pairs_[a * n + b].tangential_reduce = tangential_reduce_;
    }
  }
}

}  // namespace dem
