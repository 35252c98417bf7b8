// Prescribed rigid motions of walls: fixed, translation, rotation about an axis, and a belt
// path (straight segments and circular arcs in a plane, closed) traversed at a speed that ramps
// toward a target with a finite acceleration -- what a bucket on a belt around pulleys does.
#pragma once

#include <vector>

#include "vec.h"

namespace dem {

struct PathSegment {
  int kind;           // DEM_SEGMENT_LINE or DEM_SEGMENT_ARC
  double a0, b0;      // line: start; arc: centre (plane coordinates)
  double a1, b1;      // line: end
  double radius;      // arc
  double theta0;      // arc: start angle
  double sweep;       // arc: signed angle swept (positive = from u toward w)
  double length;
  double s_start;     // arc length at the segment's start
  double phi_start;   // tangent angle (unwrapped) at the start
};

struct PathPoint {
  Vec3 position;
  Vec3 tangent;
  double phi;        // unwrapped tangent angle in the plane
  double curvature;  // d phi / d s
};

class BeltPath {
 public:
  static constexpr int kMaxSegments = 100000;
  // segments: n rows of 6 doubles, [kind, p0, p1, p2, p3, p4]; line: (a0, b0, a1, b1, -),
  // arc: (ca, cb, radius, theta0, sweep). Throws dem::Error (argument, naming the segment) if
  // a number is not finite, a segment is degenerate, or the path is not closed.
  BeltPath(int n, const double* segments, const Vec3& origin, const Vec3& u, const Vec3& w);
  PathPoint at(double s) const;  // s taken modulo the length
  double length() const { return length_; }
  Vec3 normal() const { return normal_; }  // of the plane, u x w
  // The in-plane normal at p, normal() x tangent: left of the direction of travel (outward
  // on a loop run clockwise as seen with the normal toward the viewer).
  Vec3 side(const PathPoint& p) const { return normal_.cross(p.tangent); }

 private:
  std::vector<PathSegment> segs_;
  Vec3 origin_, u_, w_, normal_;
  double length_ = 0.0;
};

struct Belt {
  BeltPath path;
  double displacement = 0.0;
  double speed = 0.0;
  double target_speed = 0.0;
  double acceleration = 0.0;
  void advance(double dt);
};

enum class MotionKind { kStatic, kTranslation, kRotation, kBelt };

struct Motion {
  MotionKind kind = MotionKind::kStatic;
  Vec3 velocity = Vec3::Zero();  // translation
  Vec3 origin = Vec3::Zero();    // rotation
  Vec3 axis = Vec3::UnitZ();
  double omega = 0.0;
  int belt = -1;                 // belt motion
  double s0 = 0.0;               // path position of the attachment point when attached
  double belt_d0 = 0.0;          // belt displacement when attached
  double t0 = 0.0;               // time the motion was set (reference pose = pose then)
};

// A rigid pose: x = R x_ref + t, and the velocity field v(x) = v_lin + w x (x - pivot).
struct RigidPose {
  Mat3 rotation = Mat3::Identity();
  Vec3 translation = Vec3::Zero();
  Vec3 v_lin = Vec3::Zero();
  Vec3 omega = Vec3::Zero();
  Vec3 pivot = Vec3::Zero();
  // v_lin + omega x (x - pivot), written out as Eigen evaluates it (the same bits): its
  // scalars stay in registers for the caller, not stored and read back as a vector.
  Vec3 velocity_at(const Vec3& x) const {
    const double r0 = x[0] - pivot[0], r1 = x[1] - pivot[1], r2 = x[2] - pivot[2];
    return Vec3(v_lin[0] + (omega[1] * r2 - omega[2] * r1), v_lin[1] + (omega[2] * r0 - omega[0] * r2),
                v_lin[2] + (omega[0] * r1 - omega[1] * r0));
  }
};

RigidPose pose_at(const Motion& m, double time, const std::vector<Belt>& belts);

}  // namespace dem
