"""Benchmark cases shared by the DEM tools (tools/bench_dem.py, and the box of
tools/liggghts_cases/box.py that tools/compare_liggghts.py and tools/dem_profile_case.py run).

Not a command line: the tools import it from their own folder, so all time exactly the same
start state."""
from __future__ import annotations

import math

import numpy as np

BOX_RADIUS, BOX_SPACING, BOX_LAYERS = 0.005, 0.012, 20
"""The settling box: spheres of radius BOX_RADIUS on a jittered lattice, about BOX_LAYERS layers."""


def box_state(n: int, seed: int):
    """A jittered lattice of n spheres (about BOX_LAYERS layers) in a square box, random
    small velocities; returns (width, x (n,3), v (n,3))."""
    side = math.ceil(math.sqrt(n / BOX_LAYERS))
    width = side * BOX_SPACING
    k = np.arange(n)
    ix, iy, iz = k % side, (k // side) % side, k // (side * side)
    x = np.stack([(ix + 0.5) * BOX_SPACING, (iy + 0.5) * BOX_SPACING,
                  BOX_RADIUS + 0.001 + iz * BOX_SPACING], axis=1).astype(float)
    rng = np.random.default_rng(seed)
    x += rng.uniform(-0.0009, 0.0009, size=x.shape)
    v = rng.uniform(-0.05, 0.05, size=x.shape)
    return width, x, v
