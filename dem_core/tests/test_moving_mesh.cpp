// Moving walls: contacts use the wall's velocity at the contact point.
//  - A sphere at rest on a plate that starts translating at V ends up rolling at 2V/7
//    (friction, angular momentum about the contact point).
//  - A sphere held by friction and rolling resistance on a turntable turns with it.
//  - Rebound inside a box made of 12 triangles equals rebound inside the same box of 6 planes.
//  - A belt path carries a mesh along lines and arcs at the belt speed, turning with it.
#include "check.h"
#include "dem_core.h"

using dem::Vec3;

static double resting_z(double r) { return r - 2e-5; }

int main() {
  check::guard("translating plate", [] {
    dem::Simulation s(1e-5, Vec3(0, 0, -9.81), Vec3(-1, -1, -0.1), Vec3(1, 1, 1), {false, false, false}, 1);
    const int t = s.add_material(check::material(0.5, 0.4));
    const int m = check::add_plate(s, 0.0, 0.0, 0.0, 0.9, t);
    check::add_one(s, Vec3(0, 0, resting_z(0.01)), 0.01, t);
    s.step(10000);
    dem::Motion mo;
    mo.kind = dem::MotionKind::kTranslation;
    mo.velocity = Vec3(0.5, 0, 0);
    s.set_motion(m, mo);
    s.step(30000);
    check::near("sphere on a plate moving at V rolls at 2V/7", s.particles().v(0, 0), 2.0 / 7.0 * 0.5, 0.02);
  });
  check::guard("turntable", [] {
    dem::Simulation s(1e-5, Vec3(0, 0, -9.81), Vec3(-1, -1, -0.1), Vec3(1, 1, 1), {false, false, false}, 1);
    const int t = s.add_material(check::material(0.5, 0.8, 0.5));
    const int m = check::add_plate(s, 0.0, 0.0, 0.0, 0.9, t);
    check::add_one(s, Vec3(0.2, 0, resting_z(0.01)), 0.01, t);
    s.step(10000);
    dem::Motion mo;
    mo.kind = dem::MotionKind::kRotation;
    mo.origin = Vec3::Zero();
    mo.axis = Vec3::UnitZ();
    mo.omega = 0.5;
    s.set_motion(m, mo);
    const double quarter = (dem::kPi / 2) / 0.5;
    s.step(static_cast<int64_t>(quarter / 1e-5));
    const Vec3 x = s.particles().x.col(0);
    const double angle = std::atan2(x[1], x[0]) * 180.0 / dem::kPi;
    check::abs_near("sphere on a turntable turned with it by 90 deg [deg]", angle, 90.0, 2.0);
    check::abs_near("and stayed at its radius [m]", std::hypot(x[0], x[1]), 0.2, 0.002);
  });
  check::guard("box of triangles vs planes", [] {
    Vec3 traj[2];
    for (int use_mesh = 0; use_mesh < 2; ++use_mesh) {
      dem::Simulation s(1e-5, Vec3(0, 0, -9.81), Vec3(-0.01, -0.01, -0.01), Vec3(0.21, 0.21, 0.21), {false, false, false}, 1);
      const int t = s.add_material(check::material(0.6, 0.3));
      if (use_mesh) {
        const double L = 0.2;
        std::vector<double> v;
        for (int k = 0; k < 8; ++k) { v.push_back((k & 1) * L); v.push_back(((k >> 1) & 1) * L); v.push_back(((k >> 2) & 1) * L); }
        const int tri[36] = {0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1,
                             2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3};
        s.add_mesh(8, v.data(), 12, tri, t);
      } else {
        for (int k = 0; k < 3; ++k) {
          Vec3 n = Vec3::Zero();
          n[k] = 1.0;
          s.add_plane(Vec3::Zero(), n, t);
          s.add_plane(Vec3::Constant(0.2), -n, t);
        }
      }
      check::add_one(s, Vec3(0.05, 0.07, 0.15), 0.01, t, Vec3(1.3, 0.9, -0.4), Vec3(5, -3, 2));
      s.step(60000);
      traj[use_mesh] = s.particles().x.col(0);
    }
    check::abs_near("rebound in a triangle box = in a plane box (position after 0.6 s) [m]", (traj[0] - traj[1]).norm(), 0.0, 1e-6);
  });
  check::guard("fine mesh edges", [] {
    // A sphere sliding then rolling over a plate of 20 x 20 squares (800 triangles, many shared
    // edges and vertices) moves exactly as on one plane: no edge or vertex is counted twice.
    Vec3 end[2];
    for (int use_mesh = 0; use_mesh < 2; ++use_mesh) {
      dem::Simulation s(1e-5, Vec3(0, 0, -9.81), Vec3(-0.1, -0.6, -0.1), Vec3(1.1, 0.6, 0.5), {false, false, false}, 1);
      const int t = s.add_material(check::material(0.5, 0.3));
      if (use_mesh) {
        const int n = 20;
        const double h = 1.0 / n;
        std::vector<double> v;
        std::vector<int> tri;
        for (int j = 0; j <= n; ++j)
          for (int i = 0; i <= n; ++i) { v.push_back(i * h); v.push_back(-0.5 + j * h); v.push_back(0.0); }
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) {
            const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            tri.insert(tri.end(), {a, b, d, a, d, c});
          }
        s.add_mesh(static_cast<int64_t>(v.size() / 3), v.data(), static_cast<int64_t>(tri.size() / 3), tri.data(), t);
      } else {
        s.add_plane(Vec3::Zero(), Vec3::UnitZ(), t);
      }
      // Launched along a diagonal so it crosses edges and vertices of the grid.
      check::add_one(s, Vec3(0.1, -0.4, 0.0099815), 0.01, t, Vec3(0.6, 0.6, 0.0));
      s.step(100000);
      end[use_mesh] = s.particles().x.col(0);
    }
    check::abs_near("sphere rolling across 800 triangles = on a plane (end position) [m]", (end[0] - end[1]).norm(), 0.0, 1e-9);
  });
  check::guard("belt path", [] {
    // Two pulleys of radius 0.25 m at z = 0 and z = 1, belt at 1 m/s on the x-z plane.
    const double R = 0.25, H = 1.0;
    const double seg[24] = {DEM_SEGMENT_LINE, R, 0, R, H, 0,
                            DEM_SEGMENT_ARC, 0, H, R, 0, dem::kPi,
                            DEM_SEGMENT_LINE, -R, H, -R, 0, 0,
                            DEM_SEGMENT_ARC, 0, 0, R, dem::kPi, dem::kPi};
    dem::BeltPath path(4, seg, Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ());
    check::near("belt length 2H + 2 pi R", path.length(), 2 * H + 2 * dem::kPi * R, 1e-12);
    dem::Simulation s(1e-4, Vec3::Zero(), Vec3(-1, -1, -1), Vec3(1, 1, 2), {false, false, false}, 1);
    const int t = s.add_material(check::material(0.5, 0.5));
    const int b = s.add_belt(path, 1.0, 10.0);
    // A small plate attached at the start of the up-leg, sticking out by 0.1 m.
    const double v[9] = {R, -0.05, 0.0, R + 0.1, -0.05, 0.0, R + 0.1, 0.05, 0.0};
    const int tri[3] = {0, 1, 2};
    const int m = s.add_mesh(3, v, 1, tri, t);
    s.attach_to_belt(m, b, 0.0);
    check::add_one(s, Vec3(0.9, 0.9, 1.9), 0.01, t);  // the step needs a particle
    // Travel H (to the head) plus a quarter of the head pulley: the plate is at the top,
    // pointing up, its tip at z = H + R + 0.1 and x = 0.
    const double dist = H + dem::kPi * R / 2;
    s.step(static_cast<int64_t>(std::llround(dist / 1.0 / 1e-4)));
    const Vec3 tip = s.mesh(m).vertices.col(1);
    check::abs_near("belt mesh tip x after H + quarter turn [m]", tip[0], 0.0, 1e-3);
    check::abs_near("belt mesh tip z after H + quarter turn [m]", tip[2], H + R + 0.1, 1e-3);
    check::abs_near("contact velocity at the tip = v (R + 0.1)/R [m/s]", s.mesh(m).pose.velocity_at(tip).norm(), (R + 0.1) / R, 1e-3);
  });
  return check::done();
}
