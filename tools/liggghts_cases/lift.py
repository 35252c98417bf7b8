"""The lifted cylinder: a column settles in an open meshed tube, the tube rises, a heap forms."""
from __future__ import annotations

import dataclasses
import math
import pathlib
import time

import numpy as np

from afrlift.dem import Simulation, Translation
from liggghts_cases.common import (GRAVITY, Mat, Result, read_dump, run_liggghts, script, write_data,
                                   write_stl_mesh)


def radial_profile_angle(x, r, rho_min: float, d: float) -> float:
    """Angle [deg] of a heap on the plane z = 0 centred on the z axis: the highest sphere top
    in radial bins of one diameter d, a straight-line fit from rho_min out to the heap's toe
    (the first bin past rho_min whose top is below 3 d)."""
    rho = np.hypot(x[:, 0], x[:, 1])
    top = x[:, 2] + r
    on = x[:, 2] > -0.005
    cen, ztop = [], []
    for lo_ in np.arange(0.0, rho[on].max() + d, d):
        sel = on & (rho >= lo_) & (rho < lo_ + d)
        c = lo_ + 0.5 * d
        if not sel.any() or c < rho_min:
            continue
        if top[sel].max() < 3 * d:
            break
        cen.append(c)
        ztop.append(top[sel].max())
    if len(cen) < 3:
        return float("nan")
    return math.degrees(math.atan(-np.polyfit(cen, ztop, 1)[0]))


# ---- lifted cylinder ---------------------------------------------------------------------------
LIFT_RADIUS = 0.005


@dataclasses.dataclass(frozen=True)
class LiftSetup:
    n: int                      # spheres in the column
    tube_radius: float          # [m]
    tube_height: float          # [m]
    lift_speed: float = 0.25    # [m/s]
    settle_steps: int = 8000    # the column settles in the tube
    lift_steps: int = 24000     # the tube rises by lift_speed * lift_steps * dt
    final_steps: int = 20000    # the heap settles
    dt: float = 5e-5
    floor_half: float = 0.35    # half side of the domain around the axis [m]


def lift_setup(quick: bool) -> LiftSetup:
    if quick:
        return LiftSetup(n=800, tube_radius=0.05, tube_height=0.25, lift_steps=20000,
                         final_steps=10000, floor_half=0.25)
    return LiftSetup(n=5000, tube_radius=0.1, tube_height=0.3)


def tube_mesh(radius: float, height: float, segments: int = 64, ring: float = 0.02):
    """An open cylinder about the z axis from z = 0 to height: (V, 3) vertices, (T, 3) triangles."""
    rings = max(1, round(height / ring))
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    zs = np.linspace(0.0, height, rings + 1)
    v = np.array([[radius * np.cos(a), radius * np.sin(a), z] for z in zs for a in ang])
    t = []
    for k in range(rings):
        for j in range(segments):
            a, b = k * segments + j, k * segments + (j + 1) % segments
            t += [[a, b, b + segments], [a, b + segments, a + segments]]
    return v, np.array(t, dtype=np.int32)


def lift_column(s: LiftSetup, seed: int = 3):
    """A jittered lattice of s.n spheres inside the tube, lowest layers first: (n, 3)."""
    sp = 2 * LIFT_RADIUS + 0.0005
    reach = s.tube_radius - LIFT_RADIUS - 0.001
    g = np.arange(-reach, reach + 1e-12, sp)
    disk = np.array([(x, y) for x in g for y in g if x * x + y * y <= reach ** 2])
    layers = math.ceil(s.n / len(disk))
    pts = np.concatenate([np.column_stack([disk, np.full(len(disk), LIFT_RADIUS + 0.001 + k * sp)])
                          for k in range(layers)])[:s.n]
    if pts[:, 2].max() + LIFT_RADIUS > s.tube_height:
        raise ValueError(f"{s.n} spheres do not fit in a tube of height {s.tube_height} m")
    rng = np.random.default_rng(seed)
    return pts + rng.uniform(-0.0002, 0.0002, size=pts.shape)


def run_lift_ours(s: LiftSetup, mat: Mat, x0, lo, hi):
    v, t = tube_mesh(s.tube_radius, s.tube_height)
    with Simulation(dt=s.dt, gravity=(0, 0, -GRAVITY), domain=(lo, hi), threads=1,
                    skin=0.5 * LIFT_RADIUS) as sim:
        c0 = time.process_time()
        typ = sim.add_material(mat.ours())
        sim.add_plane((0, 0, 0), (0, 0, 1), typ)
        tube = sim.add_mesh(v, t, typ)
        w = 0.01  # where LIGGGHTS loses atoms: along the sides of the domain
        sim.add_sink((lo[0], lo[1], lo[2]), (lo[0] + w, hi[1], hi[2]))
        sim.add_sink((hi[0] - w, lo[1], lo[2]), (hi[0], hi[1], hi[2]))
        sim.add_sink((lo[0], lo[1], lo[2]), (hi[0], lo[1] + w, hi[2]))
        sim.add_sink((lo[0], hi[1] - w, lo[2]), (hi[0], hi[1], hi[2]))
        sim.add_particles(x0, radius=LIFT_RADIUS, material=typ)
        psteps, el = 0.0, 0.0
        for k, steps in enumerate((s.settle_steps, s.lift_steps, s.final_steps)):
            if k > 0:  # lift, then stop
                sim.set_motion(tube, Translation((0.0, 0.0, s.lift_speed)) if k == 1 else None)
            t0 = time.perf_counter()
            sim.step(steps)
            el += time.perf_counter() - t0
            psteps += sim.get_natoms() * steps
        cpu = psteps / (time.process_time() - c0)
        return sim.extract_atoms(), psteps / el, cpu


def case_lift(mu_r: float, model: str, workdir: pathlib.Path, a) -> Result:
    """A column in a tube on a plane; the tube is lifted and the column collapses into a heap:
    its angle (radial_profile_angle from the tube radius out)."""
    s = lift_setup(a.quick)
    mat = Mat(rolling_friction=mu_r, rolling_model=model)
    x0 = lift_column(s)
    top = s.tube_height + s.lift_speed * s.lift_steps * s.dt + 0.05
    lo, hi = (-s.floor_half, -s.floor_half, -0.02), (s.floor_half, s.floor_half, top)
    at, pss_ours, cpu_ours = run_lift_ours(s, mat, x0, lo, hi)
    tag = f"lift_mur{mu_r}_{model}"
    np.savez(workdir / f"{tag}_ours.npz", x=at["x"], radius=at["radius"], v=at["v"])
    d = 2 * LIFT_RADIUS
    ang_ours = radial_profile_angle(at["x"], at["radius"], s.tube_radius * 0.5, d)
    v, t = tube_mesh(s.tube_radius, s.tube_height)
    stl = workdir / "tube.stl"
    write_stl_mesh(stl, v, t, "tube")
    data = workdir / f"lift_{s.n}.data"
    write_data(data, x0, np.zeros_like(x0), LIFT_RADIUS, mat.density, lo, hi)
    dump = workdir / f"{tag}.dump"
    text = script("lift.in", mat, s.dt, 0.5 * LIFT_RADIUS, f"read_data       {data.name}",
                  stl=stl.name, lift_speed=s.lift_speed, settle_steps=s.settle_steps,
                  lift_steps=s.lift_steps, final_steps=s.final_steps, dump=dump.name)
    run = run_liggghts(text, workdir, tag, a.timeout)
    run.result()
    xs = read_dump(dump)
    ang_lig = radial_profile_angle(xs[:, 1:4], xs[:, 4], s.tube_radius * 0.5, d)
    loops = run.loops[:-1]  # the last is `run 0`
    work = sum(st * n for _, st, n in loops)
    zmax_ours, zmax_lig = float((at["x"][:, 2] + at["radius"]).max()), float((xs[:, 3] + xs[:, 4]).max())
    return Result(f"lift {model} mu_r={mu_r}", "angle [deg]", ang_ours, ang_lig, pss_ours,
                  work / sum(sec for sec, _, _ in loops),
                  f"N {s.n}; heap top ours {zmax_ours:.3f} LIG {zmax_lig:.3f} m; left ours "
                  f"{len(at['x'])} LIG {len(xs)}; diff {ang_ours - ang_lig:+.2f} deg",
                  cpu_ours=cpu_ours, cpu_lig=work / run.cpu)

