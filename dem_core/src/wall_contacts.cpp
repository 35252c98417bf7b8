#include "wall_contacts.h"

#include <algorithm>
#include <cmath>

namespace dem {

namespace {

bool face_has(const WallCandidate& f, int v) {
  return f.corner[0] == v || f.corner[1] == v || f.corner[2] == v;
}

}  // namespace

int reduce_wall_candidates(WallCandidate* c, int n) {
  // Deepest first, so duplicates keep the closest point.
  std::sort(c, c + n, [](const WallCandidate& a, const WallCandidate& b) {
    if (a.dist != b.dist) return a.dist < b.dist;
    if (a.mesh != b.mesh) return a.mesh < b.mesh;
    return a.tri < b.tri;
  });
  std::array<WallCandidate, 64> out;
  int kept = 0;
  for (int k = 0; k < n && kept < static_cast<int>(out.size()); ++k) {
    const WallCandidate& cand = c[k];
    bool drop = false;
    // Any feature: a closer kept contact of the same mesh at the same point is the same touch
    // (a point on a shared edge can test as inside both triangles).
    for (int q = 0; q < kept && !drop; ++q) {
      const WallCandidate& o = out[q];
      if (o.mesh == cand.mesh && (o.point - cand.point).squaredNorm() <= 1e-18 + 1e-12 * cand.dist * cand.dist)
        drop = true;
    }
    if (!drop && cand.feature != Feature::kFace) {
      for (int q = 0; q < n && !drop; ++q) {
        const WallCandidate& f = c[q];
        if (f.mesh != cand.mesh || f.feature != Feature::kFace) continue;
        drop = cand.feature == Feature::kEdge ? face_has(f, cand.va) && face_has(f, cand.vb)
                                              : face_has(f, cand.va);
      }
      for (int q = 0; q < kept && !drop; ++q) {
        const WallCandidate& o = out[q];
        if (o.mesh != cand.mesh) continue;
        // in the tangent plane of a closer kept contact: the same flat surface seen again
        if (std::fabs((cand.point - o.point).dot(o.normal)) <= 1e-9 + 1e-6 * o.dist) drop = true;
        if (cand.feature == Feature::kVertex && o.feature == Feature::kEdge &&
            (o.va == cand.va || o.vb == cand.va))
          drop = true;
      }
    }
    if (!drop) out[kept++] = cand;
  }
  kept = std::min(kept, kWallSlots);
  std::copy(out.begin(), out.begin() + kept, c);
  return kept;
}

}  // namespace dem
