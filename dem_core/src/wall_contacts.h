// Particle-wall contacts: each particle keeps a few slots of wall contact history, keyed by
// (mesh, triangle). Face, edge and vertex contacts of one mesh are reduced so that a flat or
// concave surface made of many triangles pushes once: an edge or vertex contact is dropped
// when a face contact of the same mesh shares that edge or vertex, or when a closer contact
// already kept on the same mesh has it in its tangent plane (the same flat surface, seen again
// through a neighbouring triangle) or sits at the same point.
#pragma once

#include <array>

#include "contact_law.h"
#include "mesh.h"

namespace dem {

constexpr int kWallSlots = 6;

struct WallSlot {
  int mesh = -1;
  int tri = -1;
  ContactHistory history;
};

struct WallCandidate {
  int mesh;
  int tri;
  Feature feature;
  int va, vb;        // global vertex ids of the edge / vertex (-1 unused)
  Vec3 point;        // closest point on the wall
  Vec3 normal;       // unit vector from the point to the particle centre
  double dist;
  int corner[3];     // vertex ids of the triangle (faces only)
};

// Removes the candidates that double count a surface; keeps at most kWallSlots, deepest first.
int reduce_wall_candidates(WallCandidate* c, int n);

}  // namespace dem
