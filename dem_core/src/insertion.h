// What one insertion asked for and what it placed: the bridge reports a shortfall with these
// numbers (a box that holds a few hundred spheres asked for ten million).
#pragma once

#include <cstdint>

namespace dem {

struct InsertReport {
  int64_t requested = 0;       // particles asked for (from the count, or the mass and the PSD)
  int64_t inserted = 0;        // particles placed
  double inserted_mass = 0.0;  // their mass [kg]
  double capacity = 0.0;       // about how many particles of the PSD the region holds at the
                               // random-sequential-packing limit (kPackingLimit of its volume)
  bool stopped = false;        // a size class was given up after kMaxConsecutiveFailures
};

// Random sequential addition of equal spheres jams at a solid fraction of 0.384.
constexpr double kPackingLimit = 0.384;
// Placements tried per particle before it counts as a failure.
constexpr int kAttemptsPerParticle = 2000;
// Consecutive failed particles after which the rest of a size class is given up: the region
// is full for that size, and trying every remaining particle would cost hours.
constexpr int kMaxConsecutiveFailures = 50;

}  // namespace dem
