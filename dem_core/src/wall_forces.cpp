// A particle's wall contacts: the triangles and planes within its reach are tested, the
// contacts that double count a surface are dropped (wall_contacts.h), each contact finds its
// history among last step's slots, and the contact law gives its force and torques.
#include <algorithm>
#include <cmath>
#include <new>

#include "simulation.h"

namespace dem {

namespace {

constexpr int kMaxWallCandidates = 64;

// Matches this step's contacts to last step's slots (the first n_slots of them; the others are
// empty): the same triangle first, then a lost contact of the same mesh (the particle slid onto
// the next triangle); -1: a fresh contact.
void match_wall_slots(const WallSlot* slots, int n_slots, const WallCandidate* cand, int nc,
                      int* matched) {
  bool used[kWallSlots] = {false};
  for (int k = 0; k < nc; ++k) {
    matched[k] = -1;
    for (int s = 0; s < n_slots; ++s)
      if (!used[s] && slots[s].mesh == cand[k].mesh && slots[s].tri == cand[k].tri) { matched[k] = s; used[s] = true; break; }
  }
  for (int k = 0; k < nc; ++k) {
    if (matched[k] >= 0) continue;
    for (int s = 0; s < n_slots; ++s)
      if (!used[s] && slots[s].mesh == cand[k].mesh) { matched[k] = s; used[s] = true; break; }
  }
}

}  // namespace

int Simulation::wall_candidates(int i, WallCandidate* cand) const {
  const Vec3 x = p_.x.col(i);
  const double r = p_.radius[i];
  const double reject2 = r * r * kBoxRejectMargin;
  int nc = 0;
  for (int e = wall_start_[i]; e < wall_start_[i + 1]; ++e) {
    const int id = wall_items_[e];
    Vec3 a, b, c;
    if (id < first_moving_id_) {
      const std::array<Vec3, 3>& corners = static_corners_[id];
      a = corners[0];
      b = corners[1];
      c = corners[2];
    } else {  // a moving triangle: where its mesh is at this step
      const TriangleRef ref = tri_refs_[id];
      const Mesh& m = meshes_[ref.mesh];
      const auto& t = m.triangles[ref.tri];
      a = m.vertices.col(t[0]);
      b = m.vertices.col(t[1]);
      c = m.vertices.col(t[2]);
    }
    // a box out of reach rules the triangle out without the closest point (most of a flat
    // floor's triangles near a sphere resting on one)
    if (triangle_box_distance2(x, a, b, c) > reject2) continue;
    const ClosestPoint cp = closest_point_on_triangle(x, a, b, c);
    const double d2 = (x - cp.point).squaredNorm();
    if (d2 >= r * r || d2 == 0.0 || nc >= kMaxWallCandidates) continue;
    const TriangleRef ref = tri_refs_[id];
    const auto& t = meshes_[ref.mesh].triangles[ref.tri];
    WallCandidate& w = cand[nc++];
    w.mesh = ref.mesh;
    w.tri = ref.tri;
    w.feature = cp.feature;
    w.va = cp.v0 >= 0 ? t[cp.v0] : -1;
    w.vb = cp.v1 >= 0 ? t[cp.v1] : -1;
    w.point = cp.point;
    w.dist = std::sqrt(d2);
    w.normal = (x - cp.point) / w.dist;
    w.corner[0] = t[0]; w.corner[1] = t[1]; w.corner[2] = t[2];
  }
  const uint32_t near = near_planes_[i];
  for (size_t k = 0; near != 0u && k < planes_.size(); ++k) {
    if (k < 32 && !(near & (1u << k))) continue;
    const int pm = planes_[k];
    const Mesh& m = meshes_[pm];
    const double dist = (x - m.plane_point).dot(m.plane_normal);
    if (dist < r && dist > 0.0 && nc < kMaxWallCandidates) {
      WallCandidate& w = cand[nc++];
      w.mesh = pm; w.tri = 0; w.feature = Feature::kFace; w.va = w.vb = -1;
      w.point = x - dist * m.plane_normal;
      w.dist = dist;
      w.normal = m.plane_normal;
      w.corner[0] = w.corner[1] = w.corner[2] = -1;
    }
  }
  return nc;
}

void Simulation::wall_contacts(int i, Vec3& force, Vec3& torque, CdtWallSums& rolling) {
  WallSlot* slots = &wall_slots_[static_cast<size_t>(i) * kWallSlots];
  WallCandidate cand[kMaxWallCandidates];
  int nc = wall_candidates(i, cand);
  // Only the slots in use are read or cleared (each slot is a cache line of its own, about):
  // most particles touch no wall or one.
  const int in_use = wall_in_use_[i];
  if (nc == 0) {
    if (in_use) {
      for (int s = 0; s < in_use; ++s) slots[s] = WallSlot{};
      wall_in_use_[i] = 0;
    }
    return;
  }
  // one candidate is kept as it is (reduce_wall_candidates would keep it), without the sort
  if (nc > 1) nc = reduce_wall_candidates(cand, nc);
  int matched[kWallSlots];
  match_wall_slots(slots, in_use, cand, nc, matched);

  // This step's slots, built only as far as there are contacts (not all kWallSlots, each
  // zeroed and copied, for the one contact most particles at a wall have).
  union NextSlots {
    WallSlot s[kWallSlots];
    NextSlots() {}
    ~NextSlots() {}
  } next_slots;
  WallSlot* next = next_slots.s;
  const Vec3 x = p_.x.col(i), v = p_.v.col(i), w = p_.omega.col(i);
  const double r = p_.radius[i];
  for (int k = 0; k < nc; ++k) {
    const WallCandidate& cw = cand[k];
    const Mesh& m = meshes_[cw.mesh];
    new (&next[k]) WallSlot{cw.mesh, cw.tri,
                            matched[k] >= 0 ? slots[matched[k]].history : ContactHistory{}};
    ContactInput c;
    c.n = (x - cw.point) / cw.dist;
    c.overlap = r - cw.dist;
    c.r_eff = r;
    c.m_eff = p_.mass[i];
    // The contact point halfway into the overlap, as LIGGGHTS' default surface model and as
    // between two spheres: Y* treats the wall as an elastic body, and a wall of the
    // particle's material takes half the deformation (a rigid one would put it at r - overlap).
    c.arm_i = r - 0.5 * c.overlap;
    c.arm_j = 0.0;
    const PairParams& pp = materials_.pair(p_.type[i], m.type);
    c.area = pp.cohesion > 0.0 ? contact_area_wall(c.overlap, r) : 0.0;
    // (component by component, as Eigen evaluates it: built in registers, not read back from
    // the stack a vector at a time, which stalls on the scalar stores that wrote it)
    Vec3 v_wall = Vec3::Zero(), w_wall = Vec3::Zero();
    if (!m.is_plane) {
      v_wall = m.pose.velocity_at(cw.point);
      w_wall = m.pose.omega;
    }
    const Vec3 wxn = w.cross(c.n);
    for (int k = 0; k < 3; ++k) c.v_rel[k] = v[k] - c.arm_i * wxn[k] - v_wall[k];
    c.w_rel = w - w_wall;
    const ContactOutput out = contact_force(c, pp, dt_, next[k].history);
    force += out.force;
    torque += out.torque_i;
    rolling.rolling += out.rolling;
    rolling.capacity += out.rolling_capacity;
    rolling.w_ref += out.rolling_capacity * w_wall;
  }
  for (int s = 0; s < nc; ++s) slots[s] = next[s];
  for (int s = nc; s < in_use; ++s) slots[s] = WallSlot{};
  wall_in_use_[i] = static_cast<uint8_t>(nc);
}

}  // namespace dem
