// Triangle-mesh walls (and infinite planes) with a prescribed rigid motion. The mesh keeps its
// vertices in a reference pose and the current ones; the contact search reads the current ones.
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include "kinematics.h"
#include "vec.h"

namespace dem {

// Which part of a triangle the closest point lies on.
enum class Feature : int { kFace = 0, kEdge = 1, kVertex = 2 };

struct ClosestPoint {
  Vec3 point;
  Feature feature;
  int v0, v1;  // local vertex slots (0..2) of the edge or vertex; -1 when unused
};

// Closest point of triangle (a, b, c) to p, with the feature it lies on (Voronoi regions).
ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                       const Vec3& c);

// Squared distance from p to the bounding box of triangle (a, b, c): never more than to the
// triangle itself, and a few comparisons instead of the closest point. A caller that rejects
// with it leaves the exact test's decisions as they were when it rejects only past a relative
// margin far above the rounding of either distance (kBoxRejectMargin).
inline double triangle_box_distance2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double lo = std::min(a[k], std::min(b[k], c[k]));
    const double hi = std::max(a[k], std::max(b[k], c[k]));
    const double out = std::max(lo - p[k], p[k] - hi);
    if (out > 0.0) d2 += out * out;
  }
  return d2;
}
constexpr double kBoxRejectMargin = 1.0 + 1e-6;

struct Mesh {
  int type = 0;
  bool is_plane = false;
  Vec3 plane_point = Vec3::Zero();   // planes: a point and the unit normal of the open side
  Vec3 plane_normal = Vec3::UnitZ();
  Vec3Array reference;               // vertices at the reference pose (when motion was set)
  Vec3Array vertices;                // current vertices
  std::vector<std::array<int, 3>> triangles;
  Motion motion;
  RigidPose pose;                    // current pose relative to the reference

  bool moving() const { return motion.kind != MotionKind::kStatic; }
  void update(double time, const std::vector<Belt>& belts);
  // Re-base the reference pose on the current vertices (before a new motion starts).
  void rebase(double time);
};

}  // namespace dem
