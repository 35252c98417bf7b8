#include "particles.h"

namespace dem {

namespace {

template <typename T>
void permute_vector(std::vector<T>& a, const std::vector<int>& order) {
  std::vector<T> out(order.size());
  for (size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}

void permute_columns(Vec3Array& a, const std::vector<int>& order) {
  Vec3Array out(3, static_cast<Eigen::Index>(order.size()));
  for (size_t k = 0; k < order.size(); ++k) out.col(k) = a.col(order[k]);
  a.swap(out);
}

}  // namespace

void Particles::resize(size_t n) {
  const Eigen::Index old = static_cast<Eigen::Index>(size());
  const Eigen::Index nn = static_cast<Eigen::Index>(n);
  for (Vec3Array* a : {&x, &v, &omega, &force, &torque, &x_at_build}) {
    a->conservativeResize(3, nn);
    if (nn > old) a->rightCols(nn - old).setZero();
  }
  radius.resize(n, 0.0);
  mass.resize(n, 0.0);
  inv_mass.resize(n, 0.0);
  inv_inertia.resize(n, 0.0);
  type.resize(n, 0);
  tag.resize(n, 0);
  id.resize(n, 0);
}

void Particles::set(size_t k, const Vec3& xi, const Vec3& vi, const Vec3& wi, double r,
                    double density, int t, int tg, int64_t identifier) {
  x.col(k) = xi;
  v.col(k) = vi;
  omega.col(k) = wi;
  force.col(k).setZero();
  torque.col(k).setZero();
  x_at_build.col(k) = xi;
  const double m = density * 4.0 / 3.0 * kPi * r * r * r;
  radius[k] = r;
  mass[k] = m;
  inv_mass[k] = 1.0 / m;
  inv_inertia[k] = 1.0 / (0.4 * m * r * r);
  type[k] = t;
  tag[k] = tg;
  id[k] = identifier;
}

void Particles::permute(const std::vector<int>& order) {
  for (Vec3Array* a : {&x, &v, &omega, &force, &torque, &x_at_build}) permute_columns(*a, order);
  permute_vector(radius, order);
  permute_vector(mass, order);
  permute_vector(inv_mass, order);
  permute_vector(inv_inertia, order);
  permute_vector(type, order);
  permute_vector(tag, order);
  permute_vector(id, order);
}

void Particles::remove(const std::vector<char>& flag) {
  std::vector<int> keep;
  keep.reserve(size());
  for (size_t i = 0; i < size(); ++i)
    if (!flag[i]) keep.push_back(static_cast<int>(i));
  permute(keep);
}

}  // namespace dem
