// The walls of a simulation: triangle meshes and planes, their rigid motions (static,
// translation, rotation, carried by a belt) and the belts, each validated when it is added.
#include <algorithm>
#include <cmath>

#include "checks.h"
#include "error.h"
#include "simulation.h"

namespace dem {

void Simulation::check_mesh(int m, const char* what) const {
  if (m < 0 || m >= static_cast<int>(meshes_.size()))
    throw argument_error(std::string(what) + " = " + std::to_string(m) + " is not a mesh: " +
                         std::to_string(meshes_.size()) + " walls are defined");
}

const Mesh& Simulation::mesh(int m) const {
  check_mesh(m, "mesh");
  return meshes_[m];
}

int Simulation::add_mesh(int64_t nv, const double* vertices, int64_t nt, const int* triangles, int type) {
  materials_.check_type(type, "type");
  if (nv < 3) throw argument_error("n_vertices = " + std::to_string(nv) + " is invalid: a mesh needs at least 3 vertices");
  if (nt < 1) throw argument_error("n_triangles = " + std::to_string(nt) + " is invalid: a mesh needs at least 1 triangle");
  if (!vertices || !triangles) throw argument_error("vertices and triangles are required");
  Mesh m;
  m.type = type;
  m.vertices.resize(3, nv);
  for (int64_t k = 0; k < nv; ++k) {
    const Vec3 x(vertices[3 * k], vertices[3 * k + 1], vertices[3 * k + 2]);
    if (!finite3(x)) throw argument_error("vertices[" + std::to_string(k) + "] is not finite");
    m.vertices.col(k) = x;
  }
  for (int64_t k = 0; k < nt; ++k) {
    std::array<int, 3> t{triangles[3 * k], triangles[3 * k + 1], triangles[3 * k + 2]};
    for (int c = 0; c < 3; ++c)
      if (t[c] < 0 || t[c] >= nv)
        throw argument_error("triangles[" + std::to_string(k) + "] refers to vertex " + std::to_string(t[c]) + "; allowed 0.." + std::to_string(nv - 1));
    const Vec3 a = m.vertices.col(t[0]), b = m.vertices.col(t[1]), c = m.vertices.col(t[2]);
    if ((b - a).cross(c - a).norm() <= 1e-14 * std::max(1e-30, (b - a).squaredNorm()))
      throw argument_error("triangles[" + std::to_string(k) + "] is degenerate (zero area)");
    m.triangles.push_back(t);
  }
  m.reference = m.vertices;
  meshes_.push_back(std::move(m));
  statics_dirty_ = true;
  need_rebuild_ = true;
  return static_cast<int>(meshes_.size()) - 1;
}

int Simulation::add_plane(const Vec3& point, const Vec3& normal, int type) {
  materials_.check_type(type, "type");
  if (!finite3(point) || !finite3(normal) || normal.norm() == 0.0)
    throw argument_error("plane needs a finite point and a non-zero normal, got " + vec_str(point) + ", " + vec_str(normal));
  Mesh m;
  m.type = type;
  m.is_plane = true;
  m.plane_point = point;
  m.plane_normal = normal.normalized();
  meshes_.push_back(std::move(m));
  planes_.push_back(static_cast<int>(meshes_.size()) - 1);
  return static_cast<int>(meshes_.size()) - 1;
}

void Simulation::set_motion(int mesh, const Motion& motion) {
  check_mesh(mesh, "mesh");
  Mesh& m = meshes_[mesh];
  if (m.is_plane && motion.kind != MotionKind::kStatic)
    throw argument_error("mesh " + std::to_string(mesh) + " is a plane; planes cannot move (use a triangle mesh)");
  Motion mo = motion;
  if (mo.kind == MotionKind::kRotation) {
    if (!finite3(mo.axis) || mo.axis.norm() == 0.0) throw argument_error("rotation axis must be a non-zero vector");
    if (!finite3(mo.origin) || !std::isfinite(mo.omega)) throw argument_error("rotation origin and omega must be finite");
    mo.axis.normalize();
  }
  if (mo.kind == MotionKind::kTranslation && !finite3(mo.velocity))
    throw argument_error("translation velocity must be finite, got " + vec_str(mo.velocity));
  const bool was_moving = m.moving();
  m.rebase(time_);
  mo.t0 = time_;
  if (mo.kind == MotionKind::kBelt) mo.belt_d0 = belts_[mo.belt].displacement;
  m.motion = mo;
  m.update(time_, belts_);
  if (was_moving != m.moving()) statics_dirty_ = true;
  need_rebuild_ = true;
}

int Simulation::add_belt(const BeltPath& path, double speed, double acceleration) {
  if (!std::isfinite(speed)) throw argument_error("belt speed must be finite");
  if (!(std::isfinite(acceleration) && acceleration > 0.0))
    throw argument_error("belt acceleration = " + std::to_string(acceleration) + " is invalid: must be > 0 m/s^2");
  Belt b{path, 0.0, speed, speed, acceleration};
  belts_.push_back(b);
  return static_cast<int>(belts_.size()) - 1;
}

const Belt& Simulation::belt(int b) const {
  if (b < 0 || b >= static_cast<int>(belts_.size()))
    throw argument_error("belt = " + std::to_string(b) + " is not a belt: " + std::to_string(belts_.size()) + " are defined");
  return belts_[b];
}

void Simulation::attach_to_belt(int mesh, int b, double s0) {
  belt(b);
  if (!std::isfinite(s0)) throw argument_error("s0 must be finite");
  Motion mo;
  mo.kind = MotionKind::kBelt;
  mo.belt = b;
  mo.s0 = s0;
  set_motion(mesh, mo);
}

void Simulation::set_belt_speed(int b, double target) {
  belt(b);
  if (!std::isfinite(target)) throw argument_error("target_speed must be finite");
  belts_[b].target_speed = target;
}

}  // namespace dem
