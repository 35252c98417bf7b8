"""SHA-256 of the final state of a few small DEM runs, to show that a refactoring of the core
leaves its results bit for bit as they were (same inputs, same thread count, same bits).

    PYTHONPATH=python python tools/dem_state_hash.py            # one thread
    PYTHONPATH=python python tools/dem_state_hash.py --threads 2

Cases: a box of planes with cohesive cdt spheres and a sink; a rotating closed mesh drum with
epsd2 spheres; a sphere sliding onto a translating plate; cdt spheres poured onto a static
meshed floor (a grid of triangles) with sinks below and beside it. Each line: case, natoms, hash of
positions, velocities, angular velocities and ids (sorted by id), and of the sink masses.
"""
from __future__ import annotations

import argparse
import hashlib
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))

from afrlift.dem import Material, Rotation, Simulation, Translation  # noqa: E402


def digest(sim: Simulation, sinks=()) -> str:
    at = sim.extract_atoms()
    order = np.argsort(at["id"], kind="stable")
    h = hashlib.sha256()
    for key in ("x", "v", "omega", "id"):
        h.update(np.ascontiguousarray(at[key][order]).tobytes())
    for s in sinks:
        for tag, mass in sorted(sim.sink_masses(s).items()):
            h.update(np.array([tag, mass], dtype=float).tobytes())
    return f"{len(order):6d} {h.hexdigest()[:32]}"


def box(threads: int) -> str:
    mat = Material(young=5e6, poisson=0.3, density=700.0, restitution=0.4, friction=0.5,
                   rolling_friction=0.3, rolling_model="cdt", cohesion=2e3)
    with Simulation(dt=2e-5, domain=((0, 0, -0.1), (0.1, 0.1, 0.3)), threads=threads,
                    skin=0.002) as sim:
        t = sim.add_material(mat)
        for p, n in (((0, 0, 0), (1, 0, 0)), ((0.1, 0, 0), (-1, 0, 0)), ((0, 0, 0), (0, 1, 0)),
                     ((0, 0.1, 0), (0, -1, 0)), ((0, 0, 0), (0, 0, 1))):
            sim.add_plane(p, n, t)
        sink = sim.add_sink((0, 0, 0.2), (0.1, 0.1, 0.3))
        sim.insert_box((0.005, 0.005, 0.005), (0.095, 0.095, 0.25), [0.004, 0.006], [0.5, 0.5],
                       t, count=600, seed=3, v=(0.0, 0.0, 0.5))
        sim.step(3000)
        return digest(sim, [sink])


def drum(threads: int) -> str:
    seg, rings, r_d, w = 32, 3, 0.08, 0.05
    ang = np.linspace(0, 2 * np.pi, seg, endpoint=False)
    ys = np.linspace(-w / 2, w / 2, rings + 1)
    v = [[r_d * math.cos(a), y, r_d * math.sin(a)] for y in ys for a in ang] + [[0, -w / 2, 0], [0, w / 2, 0]]
    tri = []
    for k in range(rings):
        for j in range(seg):
            a, b = k * seg + j, k * seg + (j + 1) % seg
            tri += [[a, b, b + seg], [a, b + seg, a + seg]]
    c0, c1, last = len(v) - 2, len(v) - 1, rings * seg
    for j in range(seg):
        tri += [[c0, (j + 1) % seg, j], [c1, last + j, last + (j + 1) % seg]]
    mat = Material(young=5e6, poisson=0.3, density=700.0, restitution=0.4, friction=0.5,
                   rolling_friction=0.1, rolling_model="epsd2")
    with Simulation(dt=2e-5, domain=((-0.1, -0.05, -0.1), (0.1, 0.05, 0.1)), threads=threads,
                    skin=0.002) as sim:
        t = sim.add_material(mat)
        sim.add_mesh(np.array(v), np.array(tri), t, motion=Rotation((0, 0, 0), (0, 1, 0), 3.0))
        sim.insert_box((-0.05, -0.02, -0.06), (0.05, 0.02, 0.02), [0.004], [1.0], t, count=300, seed=5)
        sim.step(3000)
        return digest(sim)


def plate(threads: int) -> str:
    mat = Material(young=5e6, poisson=0.3, density=700.0, restitution=0.5, friction=0.4,
                   rolling_friction=0.2)
    v = [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
    with Simulation(dt=1e-5, domain=((-0.3, -0.3, -0.1), (0.3, 0.3, 0.2)), threads=threads) as sim:
        t = sim.add_material(mat)
        sim.add_mesh(np.array(v), np.array([[0, 1, 2], [0, 2, 3]]), t,
                     motion=Translation((0.2, 0.0, 0.0)))
        sim.add_particles([[0.0, 0.0, 0.0049], [0.02, 0.0, 0.0049]], 0.005, t, v=[[0.5, 0, 0], [0, 0.3, 0]])
        sim.step(3000)
        return digest(sim)


def floor(threads: int) -> str:
    m, a = 6, 0.06  # an m x m grid of squares, two triangles each, half side a
    c = np.linspace(-a, a, m + 1)
    v = np.array([[x, y, 0.0] for y in c for x in c])
    tri = []
    for j in range(m):
        for i in range(m):
            p0 = j * (m + 1) + i
            tri += [[p0, p0 + 1, p0 + m + 2], [p0, p0 + m + 2, p0 + m + 1]]
    mat = Material(young=5e6, poisson=0.3, density=700.0, restitution=0.4, friction=0.5,
                   rolling_friction=0.3, rolling_model="cdt")
    with Simulation(dt=2e-5, domain=((-0.1, -0.1, -0.05), (0.1, 0.1, 0.2)), threads=threads,
                    skin=0.002) as sim:
        t = sim.add_material(mat)
        sim.add_mesh(v, np.array(tri), t)
        sinks = [sim.add_sink((-0.1, -0.1, -0.05), (0.1, 0.1, -0.02)),
                 sim.add_sink((-0.1, -0.1, -0.05), (-0.065, 0.1, 0.2))]
        sim.insert_box((-0.04, -0.04, 0.01), (0.04, 0.04, 0.12), [0.004, 0.005], [0.5, 0.5],
                       t, count=400, seed=7, v=(-0.5, 0.0, -0.5))
        sim.step(8000)
        return digest(sim, sinks)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args(argv)
    for name, case in (("box", box), ("drum", drum), ("plate", plate), ("floor", floor)):
        print(f"{name:<6} {case(a.threads)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
