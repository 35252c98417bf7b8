"""The poured heap: identical batches onto a meshed square plate with a rim."""
from __future__ import annotations

import dataclasses
import math
import pathlib
import time

import numpy as np

from afrlift.dem import Simulation
from liggghts_cases.common import (GRAVITY, Mat, Result, read_dump, region_box, run_liggghts, script,
                                   write_stl)


# ---- case c: heap ------------------------------------------------------------------------------
HEAP_RADIUS = 0.005


@dataclasses.dataclass(frozen=True)
class HeapSetup:
    half_width: float      # square plate, half side [m]
    n: int                 # spheres poured
    column: float          # radius of the pouring column [m]
    release: float         # height of the lowest layer of a batch [m]
    v0: float = 1.0        # downward speed of a batch [m/s]
    batch_steps: int = 600
    settle_steps: int = 20000
    dt: float = 5e-5
    rim: float = 0.01


def heap_setup(quick: bool) -> HeapSetup:
    if quick:
        return HeapSetup(half_width=0.07, n=700, column=0.02, release=0.18, settle_steps=10000)
    return HeapSetup(half_width=0.12, n=3000, column=0.03, release=0.25)


def plate_mesh(s: HeapSetup):
    """A square plate at z = 0 of side 2*half_width with a rim of height s.rim, as a grid of
    near-square cells so no triangle is thin; returns (vertices (V,3), triangles (T,3))."""
    verts, tris = [], []

    def quad(p0, p1, p2, p3):  # four corners in order
        base = len(verts)
        verts.extend([p0, p1, p2, p3])
        tris.extend([[base, base + 1, base + 2], [base, base + 2, base + 3]])

    a = s.half_width
    m = max(1, round(2 * a / 0.02))
    c = np.linspace(-a, a, m + 1)
    for i in range(m):
        for j in range(m):
            quad((c[i], c[j], 0.0), (c[i + 1], c[j], 0.0), (c[i + 1], c[j + 1], 0.0),
                 (c[i], c[j + 1], 0.0))
    h = s.rim
    k = max(1, round(2 * a / h))
    e = np.linspace(-a, a, k + 1)
    for i in range(k):
        u0, u1 = e[i], e[i + 1]
        quad((u0, -a, 0), (u1, -a, 0), (u1, -a, h), (u0, -a, h))
        quad((u0, a, 0), (u1, a, 0), (u1, a, h), (u0, a, h))
        quad((-a, u0, 0), (-a, u1, 0), (-a, u1, h), (-a, u0, h))
        quad((a, u0, 0), (a, u1, 0), (a, u1, h), (a, u0, h))
    v = np.array(verts, dtype=float)
    t = np.array(tris, dtype=np.int32)
    # merge duplicate vertices (a closed, shared-edge mesh for both codes)
    key = np.round(v / 1e-9).astype(np.int64)
    uniq, inv = np.unique(key, axis=0, return_inverse=True)
    return uniq * 1e-9, inv.reshape(-1)[t]


def heap_batches(s: HeapSetup, seed: int = 7):
    """Identical batches for both codes: two lattice layers in a disk of radius s.column."""
    g = np.arange(-s.column, s.column + 1e-12, 0.012)
    disk = np.array([(x, y) for x in g for y in g if x * x + y * y <= s.column ** 2])
    rng = np.random.default_rng(seed)
    batches, left = [], s.n
    while left > 0:
        pts = np.concatenate([np.column_stack([disk, np.full(len(disk), s.release + 0.012 * k)])
                              for k in range(2)])[:left]
        pts = pts + rng.uniform(-0.001, 0.001, size=pts.shape)
        batches.append(pts)
        left -= len(pts)
    return batches


def heap_angle(x, r, s: HeapSetup) -> float:
    """Angle [deg] of the heap from final positions: in radial bins of one diameter from the
    plate centre, the highest sphere top; straight-line fit z(rho) over 0.2 a .. a - 1.5 d."""
    a, d = s.half_width, 2 * HEAP_RADIUS
    on = (np.abs(x[:, 0]) < a) & (np.abs(x[:, 1]) < a) & (x[:, 2] > -0.005)
    rho = np.hypot(x[on, 0], x[on, 1])
    top = x[on, 2] + r[on]
    edges = np.arange(0.0, a + 1e-12, d)
    cen, ztop = [], []
    for lo_, hi_ in zip(edges[:-1], edges[1:]):
        sel = (rho >= lo_) & (rho < hi_)
        c = 0.5 * (lo_ + hi_)
        if sel.any() and 0.2 * a <= c <= a - 1.5 * d:
            cen.append(c)
            ztop.append(top[sel].max())
    if len(cen) < 3:
        return float("nan")
    slope = np.polyfit(cen, ztop, 1)[0]
    return math.degrees(math.atan(-slope))


def run_heap_ours(s: HeapSetup, mat: Mat, threads: int = 1, seed: int = 7):
    v, t = plate_mesh(s)
    span = s.half_width + 0.1
    lo, hi = (-span, -span, -0.08), (span, span, s.release + 0.1)
    batches = heap_batches(s, seed)
    with Simulation(dt=s.dt, gravity=(0, 0, -GRAVITY), domain=(lo, hi), threads=threads,
                    skin=0.5 * HEAP_RADIUS) as sim:
        c0 = time.process_time()
        typ = sim.add_material(mat.ours())
        sim.add_mesh(v, t, typ)
        # sinks where LIGGGHTS loses atoms: below the plate and along the sides of the domain
        sim.add_sink((lo[0], lo[1], lo[2]), (hi[0], hi[1], -0.05))
        w = 0.01
        sim.add_sink((lo[0], lo[1], lo[2]), (lo[0] + w, hi[1], hi[2]))
        sim.add_sink((hi[0] - w, lo[1], lo[2]), (hi[0], hi[1], hi[2]))
        sim.add_sink((lo[0], lo[1], lo[2]), (hi[0], lo[1] + w, hi[2]))
        sim.add_sink((lo[0], hi[1] - w, lo[2]), (hi[0], hi[1], hi[2]))
        psteps, el = 0.0, 0.0
        for b in batches:
            sim.add_particles(b, radius=HEAP_RADIUS, material=typ,
                              v=np.tile([0.0, 0.0, -s.v0], (len(b), 1)))
            t0 = time.perf_counter()
            sim.step(s.batch_steps)
            el += time.perf_counter() - t0
            psteps += sim.get_natoms() * s.batch_steps
        t0 = time.perf_counter()
        sim.step(s.settle_steps)
        el += time.perf_counter() - t0
        psteps += sim.get_natoms() * s.settle_steps
        cpu = psteps / (time.process_time() - c0)
        at = sim.extract_atoms()
        return heap_angle(at["x"], at["radius"], s), psteps / el, len(at["x"]), at, cpu


def case_heap(mu_r: float, workdir: pathlib.Path, a, seed: int = 7) -> Result:
    s = heap_setup(a.quick)
    mat = Mat(rolling_friction=mu_r)
    ang_ours, pss_ours, n_ours, at, cpu_ours = run_heap_ours(s, mat, seed=seed)
    tag = f"heap_mur{mu_r}_seed{seed}"
    np.savez(workdir / f"{tag}_ours.npz", x=at["x"], radius=at["radius"], v=at["v"])
    v, t = plate_mesh(s)
    stl = workdir / "plate.stl"
    write_stl(stl, v, t)
    span = s.half_width + 0.1
    lo, hi = (-span, -span, -0.05), (span, span, s.release + 0.1)
    lines, first = [], 1
    for b in heap_batches(s, seed):
        last = first + len(b) - 1
        lines += [f"create_atoms    1 single {p[0]!r} {p[1]!r} {p[2]!r} units box" for p in b.tolist()]
        lines += [f"set             atom {first}*{last} diameter {2 * HEAP_RADIUS!r} density {mat.density!r}",
                  f"group           fresh id <> {first} {last}",
                  f"velocity        fresh set 0.0 0.0 {-s.v0!r} units box",
                  "group           fresh delete",
                  f"run             {s.batch_steps}"]
        first = last + 1
    dump = workdir / f"{tag}.dump"
    text = script("heap.in", mat, s.dt, 0.5 * HEAP_RADIUS, region_box(lo, hi), stl=stl.name,
                  v0=s.v0, batch_steps=s.batch_steps, batches="\n".join(lines),
                  settle_steps=s.settle_steps, dump=dump.name)
    run = run_liggghts(text, workdir, tag, a.timeout)
    run.result()
    xs = read_dump(dump)
    ang_lig = heap_angle(xs[:, 1:4], xs[:, 4], s)
    loops = run.loops[:-1]  # the last is `run 0`
    pss_lig = sum(st * at for _, st, at in loops) / sum(sec for sec, _, _ in loops)
    return Result(f"heap mu_r={mu_r} s{seed}", "angle [deg]", ang_ours, ang_lig, pss_ours, pss_lig,
                  f"N poured {s.n}, on plate+fallen: ours {n_ours} left, LIG {len(xs)} left; "
                  f"diff {ang_ours - ang_lig:+.2f} deg",
                  cpu_ours=cpu_ours, cpu_lig=sum(st * at for _, st, at in loops) / run.cpu)
