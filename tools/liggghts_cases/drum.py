"""The rotating mesh drum: a closed 960-triangle cylinder turning about y with a bed inside."""
from __future__ import annotations

import dataclasses
import math
import pathlib
import time

import numpy as np

from afrlift.dem import Rotation, Simulation
from liggghts_cases.common import (GRAVITY, Mat, Result, median_rate, run_liggghts, script, write_data,
                                   write_stl_mesh)


# ---- rotating mesh drum ------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class DrumSetup:
    n: int = 3000
    radius: float = 0.15        # drum radius [m]
    width: float = 0.10         # along the axis (y) [m]
    segments: int = 60          # around
    rings: int = 7              # along the axis: 2 * 60 * 7 + 2 * 60 = 960 triangles
    omega: float = 2 * math.pi / 3  # [rad/s] about +y
    r: float = 0.005
    dt: float = 2e-5
    warmup: int = 25000         # 0.5 s: the bed has fallen and turns with the drum
    steps: int = 5000           # per timed segment


def drum_setup(quick: bool) -> DrumSetup:
    return DrumSetup(n=1000, warmup=10000, steps=2000) if quick else DrumSetup()


def drum_mesh(s: DrumSetup):
    """A closed cylinder about the y axis through the origin (side in rings, fan end caps)."""
    ang = np.linspace(0, 2 * np.pi, s.segments, endpoint=False)
    ys = np.linspace(-s.width / 2, s.width / 2, s.rings + 1)
    m = s.segments
    v = [[s.radius * math.cos(a), y, s.radius * math.sin(a)] for y in ys for a in ang]
    v += [[0.0, -s.width / 2, 0.0], [0.0, s.width / 2, 0.0]]
    t = []
    for k in range(s.rings):
        for j in range(m):
            a, b = k * m + j, k * m + (j + 1) % m
            t += [[a, b, b + m], [a, b + m, a + m]]
    c0, c1, last = len(v) - 2, len(v) - 1, s.rings * m
    for j in range(m):
        t += [[c0, (j + 1) % m, j], [c1, last + j, last + (j + 1) % m]]
    return np.array(v, dtype=float), np.array(t, dtype=np.int32)


def drum_fill(s: DrumSetup, seed: int = 5):
    """A jittered lattice of s.n spheres in the lower part of the drum: (n, 3)."""
    sp = 2 * s.r + 0.0005
    reach = s.radius - s.r - 0.002
    g = np.arange(-reach, reach + 1e-12, sp)
    gy = np.arange(-s.width / 2 + s.r + 0.001, s.width / 2 - s.r - 0.001 + 1e-12, sp)
    pts = np.array([(x, y, z) for z in g for x in g for y in gy if x * x + z * z <= reach ** 2])
    if len(pts) < s.n:
        raise ValueError(f"{s.n} spheres do not fit in the drum")
    pts = pts[np.argsort(pts[:, 2], kind="stable")][:s.n]
    rng = np.random.default_rng(seed)
    return pts + rng.uniform(-0.0002, 0.0002, size=pts.shape)


def bed_angle(xcm: float, zcm: float) -> float:
    """Angle [deg] of the bed's centre of mass from straight below the axis (towards +x)."""
    return math.degrees(math.atan2(xcm, -zcm))


def case_drum(workdir: pathlib.Path, a) -> Result:
    s = drum_setup(a.quick)
    mat = Mat()
    x0 = drum_fill(s)
    span = s.radius + 0.02
    lo, hi = (-span, -s.width / 2 - 0.02, -span), (span, s.width / 2 + 0.02, span)
    v, t = drum_mesh(s)
    with Simulation(dt=s.dt, gravity=(0, 0, -GRAVITY), domain=(lo, hi), threads=1,
                    skin=0.5 * s.r) as sim:
        c0 = time.process_time()
        typ = sim.add_material(mat.ours())
        sim.add_mesh(v, t, typ, motion=Rotation((0, 0, 0), (0, 1, 0), s.omega))
        sim.add_particles(x0, radius=s.r, material=typ)
        sim.step(s.warmup)
        rates = []
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            sim.step(s.steps)
            rates.append(s.n * s.steps / (time.perf_counter() - t0))
        cpu_ours = s.n * (s.warmup + a.repeats * s.steps) / (time.process_time() - c0)
        at = sim.extract_atoms()
        ang_ours = bed_angle(float(at["x"][:, 0].mean()), float(at["x"][:, 2].mean()))
        ke_ours = sim.extract_variable("ke_trans")
    stl = workdir / "drum.stl"
    write_stl_mesh(stl, v, t, "drum")
    data = workdir / f"drum_{s.n}.data"
    write_data(data, x0, np.zeros_like(x0), s.r, mat.density, lo, hi)
    timed = "\n".join([f"run             {s.steps}"] * a.repeats)
    text = script("drum.in", mat, s.dt, 0.5 * s.r, f"read_data       {data.name}", stl=stl.name,
                  period=2 * math.pi / s.omega, warmup=s.warmup, repeats=a.repeats,
                  steps=s.steps, timed_runs=timed)
    run = run_liggghts(text, workdir, f"drum_{s.n}", a.timeout)
    words = run.result().split()
    ang_lig, ke_lig = bed_angle(float(words[4]), float(words[6])), float(words[8])
    lig_rates = [n * st / sec for sec, st, n in run.loops[1:]]
    return Result(f"drum N={s.n}", "bed angle [deg]", ang_ours, ang_lig, median_rate(rates),
                  median_rate(lig_rates),
                  f"{len(t)} triangles; ke ours {ke_ours:.3g} LIG {ke_lig:.3g} J; rates ours "
                  f"{[f'{r:.3g}' for r in rates]} LIG {[f'{r:.3g}' for r in lig_rates]}",
                  cpu_ours=cpu_ours, cpu_lig=s.n * (s.warmup + a.repeats * s.steps) / run.cpu)
