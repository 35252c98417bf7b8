// Particles as a structure of arrays: one array per quantity, 3-vectors as Eigen 3xN columns
// (the layout of numpy's (N, 3)). Reordered by cell at each neighbour rebuild for locality.
#pragma once

#include <cstdint>
#include <vector>

#include "vec.h"

namespace dem {

struct Particles {
  Vec3Array x, v, omega, force, torque;
  Vec3Array x_at_build;  // positions when the neighbour lists were last built
  std::vector<double> radius, mass, inv_mass, inv_inertia;
  std::vector<int> type, tag;
  std::vector<int64_t> id;

  size_t size() const { return radius.size(); }
  // Grows every array to n particles (new ones zero), in one allocation per array.
  void resize(size_t n);
  // Sets particle k's state; mass and inertia follow from r and density.
  void set(size_t k, const Vec3& xi, const Vec3& vi, const Vec3& wi, double r, double density,
           int t, int tg, int64_t identifier);
  // Keeps particle order[k] at position k, for every array.
  void permute(const std::vector<int>& order);
  // Removes the particles whose flag is set, keeping the others in order.
  void remove(const std::vector<char>& flag);
};

}  // namespace dem
