#include "kinematics.h"

#include <cmath>
#include <sstream>

#include "dem_core.h"
#include "error.h"

namespace dem {

BeltPath::BeltPath(int n, const double* s, const Vec3& origin, const Vec3& u, const Vec3& w)
    : origin_(origin) {
  if (n < 1 || n > kMaxSegments)
    throw argument_error("n_segments = " + std::to_string(n) + " is invalid: a belt path needs 1.." +
                         std::to_string(kMaxSegments) + " segments");
  if (!s) throw argument_error("segments must not be NULL");
  for (int k = 0; k < 6 * n; ++k)
    if (!std::isfinite(s[k]))
      throw argument_error("belt path segment " + std::to_string(k / 6) + " holds a non-finite number (" +
                           std::to_string(s[k]) + " at column " + std::to_string(k % 6) + ")");
  if (!(std::isfinite(origin.sum()) && std::isfinite(u.sum()) && std::isfinite(w.sum())))
    throw argument_error("belt path origin, u_axis and w_axis must be finite");
  if (u.norm() == 0.0 || w.norm() == 0.0 || u.cross(w).norm() < 1e-12 * u.norm() * w.norm())
    throw argument_error("belt path axes u and w must be non-zero and not parallel");
  u_ = u.normalized();
  w_ = (w - w.dot(u_) * u_).normalized();
  normal_ = u_.cross(w_);
  double phi = 0.0;
  bool first = true;
  double end_a = 0.0, end_b = 0.0, start_a = 0.0, start_b = 0.0;
  for (int k = 0; k < n; ++k) {
    const double* r = s + 6 * k;
    PathSegment g{};
    if (r[0] != DEM_SEGMENT_LINE && r[0] != DEM_SEGMENT_ARC) {
      std::ostringstream m;
      m << "belt path segment " << k << " has kind " << r[0] << "; allowed: 0 (line), 1 (arc)";
      throw argument_error(m.str());
    }
    g.kind = static_cast<int>(r[0]);
    double sa, sb, ea, eb, phi0, phi1;
    if (g.kind == DEM_SEGMENT_LINE) {
      g.a0 = r[1]; g.b0 = r[2]; g.a1 = r[3]; g.b1 = r[4];
      g.length = std::hypot(g.a1 - g.a0, g.b1 - g.b0);
      if (!(g.length > 0.0)) throw argument_error("belt path segment " + std::to_string(k) + " is a line of zero length");
      sa = g.a0; sb = g.b0; ea = g.a1; eb = g.b1;
      phi0 = phi1 = std::atan2(g.b1 - g.b0, g.a1 - g.a0);
    } else if (g.kind == DEM_SEGMENT_ARC) {
      g.a0 = r[1]; g.b0 = r[2]; g.radius = r[3]; g.theta0 = r[4]; g.sweep = r[5];
      if (!(g.radius > 0.0) || !(std::fabs(g.sweep) > 0.0))
        throw argument_error("belt path segment " + std::to_string(k) + " is an arc with radius <= 0 or zero sweep");
      g.length = g.radius * std::fabs(g.sweep);
      sa = g.a0 + g.radius * std::cos(g.theta0); sb = g.b0 + g.radius * std::sin(g.theta0);
      const double t1 = g.theta0 + g.sweep;
      ea = g.a0 + g.radius * std::cos(t1); eb = g.b0 + g.radius * std::sin(t1);
      const double sgn = g.sweep > 0 ? 1.0 : -1.0;
      phi0 = g.theta0 + sgn * kPi / 2.0;
      phi1 = phi0 + g.sweep;
    } else {
      throw argument_error("belt path segment " + std::to_string(k) + " has kind " + std::to_string(g.kind) + "; allowed: 0 (line), 1 (arc)");
    }
    if (first) {
      start_a = sa; start_b = sb; phi = phi0; first = false;
    } else {
      if (std::hypot(sa - end_a, sb - end_b) > 1e-6)
        throw argument_error("belt path segment " + std::to_string(k) + " does not start where segment " + std::to_string(k - 1) + " ends");
      // unwrap: continue from the previous end angle by the smallest turn
      double d = std::remainder(phi0 - phi, 2.0 * kPi);
      phi += d;
    }
    g.phi_start = phi;
    g.s_start = length_;
    phi += (phi1 - phi0);
    length_ += g.length;
    end_a = ea; end_b = eb;
    segs_.push_back(g);
  }
  if (std::hypot(start_a - end_a, start_b - end_b) > 1e-6)
    throw argument_error("belt path is not closed: its end is not its start");
}

PathPoint BeltPath::at(double s) const {
  s = std::fmod(s, length_);
  if (s < 0) s += length_;
  size_t k = 0;
  while (k + 1 < segs_.size() && s >= segs_[k + 1].s_start) ++k;
  const PathSegment& g = segs_[k];
  const double ds = s - g.s_start;
  double a, b, phi, curvature;
  if (g.kind == DEM_SEGMENT_LINE) {
    const double f = ds / g.length;
    a = g.a0 + f * (g.a1 - g.a0);
    b = g.b0 + f * (g.b1 - g.b0);
    phi = g.phi_start;
    curvature = 0.0;
  } else {
    const double sgn = g.sweep > 0 ? 1.0 : -1.0;
    const double th = g.theta0 + sgn * ds / g.radius;
    a = g.a0 + g.radius * std::cos(th);
    b = g.b0 + g.radius * std::sin(th);
    curvature = sgn / g.radius;
    phi = g.phi_start + curvature * ds;
  }
  PathPoint p;
  p.position = origin_ + a * u_ + b * w_;
  p.tangent = std::cos(phi) * u_ + std::sin(phi) * w_;
  p.phi = phi;
  p.curvature = curvature;
  return p;
}

void Belt::advance(double dt) {
  const double dv = acceleration * dt;
  if (speed < target_speed) speed = std::min(target_speed, speed + dv);
  else if (speed > target_speed) speed = std::max(target_speed, speed - dv);
  displacement += speed * dt;
}

RigidPose pose_at(const Motion& m, double time, const std::vector<Belt>& belts) {
  RigidPose p;
  const double t = time - m.t0;
  switch (m.kind) {
    case MotionKind::kStatic:
      break;
    case MotionKind::kTranslation:
      p.translation = m.velocity * t;
      p.v_lin = m.velocity;
      break;
    case MotionKind::kRotation: {
      p.rotation = Eigen::AngleAxisd(m.omega * t, m.axis).toRotationMatrix();
      p.translation = m.origin - p.rotation * m.origin;
      p.omega = m.omega * m.axis;
      p.pivot = m.origin;
      break;
    }
    case MotionKind::kBelt: {
      const Belt& b = belts[m.belt];
      const PathPoint ref = b.path.at(m.s0);
      const PathPoint now = b.path.at(m.s0 + b.displacement - m.belt_d0);
      p.rotation = Eigen::AngleAxisd(now.phi - ref.phi, b.path.normal()).toRotationMatrix();
      p.translation = now.position - p.rotation * ref.position;
      p.v_lin = b.speed * now.tangent;
      p.omega = b.speed * now.curvature * b.path.normal();
      p.pivot = now.position;
      break;
    }
  }
  return p;
}

}  // namespace dem
