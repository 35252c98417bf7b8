"""The contact cases: two-sphere restitution, cohesive spin-down, oblique wall impact."""
from __future__ import annotations

import math
import pathlib
import time

import numpy as np

from afrlift.dem import Simulation
from liggghts_cases.common import Mat, Result, region_box, run_liggghts, script, write_data


# ---- case a: two-sphere restitution ------------------------------------------------------------
def case_restitution(e: float, workdir: pathlib.Path, a) -> Result:
    mat = Mat(restitution=e)
    r, v_rel, dt, steps = 0.005, 1.0, 1e-6, 5000
    x1, x2 = -r - 0.001, r + 0.001
    v1, v2 = 0.5 * v_rel, -0.5 * v_rel
    lo, hi = (-0.05,) * 3, (0.05,) * 3
    # ours
    with Simulation(dt=dt, gravity=(0, 0, 0), domain=(lo, hi), threads=1, skin=0.5 * r) as sim:
        t = sim.add_material(mat.ours())
        sim.add_particles([[x1, 0, 0], [x2, 0, 0]], radius=r, material=t,
                          v=[[v1, 0, 0], [v2, 0, 0]])
        t0 = time.perf_counter()
        sim.step(steps)
        el = time.perf_counter() - t0
        at = sim.extract_atoms()
        order = np.argsort(at["id"])
        vx = at["v"][order, 0]
        e_ours = -(vx[1] - vx[0]) / (v2 - v1)
    pss_ours = 2 * steps / el
    # LIGGGHTS
    text = script("restitution.in", mat, dt, 0.5 * r, region_box(lo, hi), x1=x1, x2=x2,
                  diameter=2 * r, density=mat.density, v1=v1, v2=v2, v_rel=v_rel, steps=steps,
                  e_set=e)
    run = run_liggghts(text, workdir, f"restitution_e{e}", a.timeout)
    e_lig = float(run.result().split()[-1])
    sec, n, atoms = run.loops[-1]
    return Result(f"restitution e={e}", "e measured", e_ours, e_lig, pss_ours, atoms * n / sec,
                  f"|ours-LIG|/e = {abs(e_ours - e_lig) / e:.2e}, ours-set {e_ours - e:+.2e}; "
                  f"2 spheres: the rates are per-step overhead")


# ---- cohesive spin-down -------------------------------------------------------------------------
def cohesive_equilibrium_overlap(mat: Mat, r1: float, r2: float) -> float:
    """Overlap at which the Hertz force of two spheres equals their SJKR cohesion k_c A
    (bisection, as dem_core/tests/check.h)."""
    y_eff = mat.young / (2.0 * (1.0 - mat.poisson ** 2))
    r_eff = r1 * r2 / (r1 + r2)

    def net(o):
        d = r1 + r2 - o
        area = -math.pi / 4 * (d - r1 - r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2) / (d * d)
        return 4.0 / 3.0 * y_eff * math.sqrt(r_eff * o) * o - mat.cohesion * area

    lo, hi = 1e-15, 0.5 * min(r1, r2)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if net(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


SPIN_DOWN = dict(r=0.005, w0=2.0, dt=1e-6, steps=20000)  # dem_core/tests/test_cohesion.cpp


def case_spin_down(reduce: bool, workdir: pathlib.Path, a) -> Result:
    """Two equal spheres (r 5 mm, E 5 MPa, e 0.5, mu 0.5, k_c 1e5 J/m^3) at their cohesive
    equilibrium overlap, no gravity; sphere 1 spins at 2 rad/s about y, across the normal:
    its spin after 0.02 s (friction at a net normal force near zero)."""
    mat = Mat(restitution=0.5, cohesion=1e5, tangential_reduce=reduce)
    r, w0, dt, steps = SPIN_DOWN["r"], SPIN_DOWN["w0"], SPIN_DOWN["dt"], SPIN_DOWN["steps"]
    o = cohesive_equilibrium_overlap(mat, r, r)
    x1, x2 = -(r - 0.5 * o), r - 0.5 * o
    lo, hi = (-0.05,) * 3, (0.05,) * 3
    with Simulation(dt=dt, gravity=(0, 0, 0), domain=(lo, hi), threads=1, skin=0.5 * r,
                    tangential_reduce=reduce) as sim:
        t = sim.add_material(mat.ours())
        sim.add_particles([[x1, 0, 0], [x2, 0, 0]], radius=r, material=t, omega=[[0, w0, 0], [0, 0, 0]])
        t0 = time.perf_counter()
        sim.step(steps)
        el = time.perf_counter() - t0
        at = sim.extract_atoms()
        w_ours = float(at["omega"][np.argsort(at["id"])[0], 1])
    tag = f"spin_down_reduce_{'on' if reduce else 'off'}"
    data = workdir / f"{tag}.data"
    write_data(data, [[x1, 0, 0], [x2, 0, 0]], np.zeros((2, 3)), r, mat.density, lo, hi,
               omega=[[0, w0, 0], [0, 0, 0]])
    text = script("spin_down.in", mat, dt, 0.5 * r, f"read_data       {data.name}", w0=w0, steps=steps)
    run = run_liggghts(text, workdir, tag, a.timeout)
    w_lig = float(run.result().split()[-1])
    sec, n, atoms = run.loops[-1]
    return Result(f"spin-down reduce {'on' if reduce else 'off'}", "w_y end [1/s]", w_ours, w_lig,
                  2 * steps / el, atoms * n / sec, f"w0 = {w0}, overlap {o:.6g} m; 2 spheres")


# ---- oblique wall impact -----------------------------------------------------------------------
WALL_IMPACT = dict(r=0.005, speed=1.0, angle=25.0, dt=1e-6, steps=10000)  # test_wall_contact.cpp


def case_wall_impact(workdir: pathlib.Path, a) -> Result:
    """A sphere (r 5 mm, E 5 MPa, e 0.9, mu 0.5) hits a plane at 1 m/s, 25 deg from the normal,
    no spin, no gravity: its spin after the impact, which the contact point's arm sets."""
    mat = Mat(restitution=0.9)
    r, dt, steps = WALL_IMPACT["r"], WALL_IMPACT["dt"], WALL_IMPACT["steps"]
    ang = math.radians(WALL_IMPACT["angle"])
    vx, vz = WALL_IMPACT["speed"] * math.sin(ang), -WALL_IMPACT["speed"] * math.cos(ang)
    z0 = r + 0.0005
    lo, hi = (-0.05, -0.05, -0.01), (0.05, 0.05, 0.05)
    with Simulation(dt=dt, gravity=(0, 0, 0), domain=(lo, hi), threads=1, skin=0.5 * r) as sim:
        t = sim.add_material(mat.ours())
        sim.add_plane((0, 0, 0), (0, 0, 1), t)
        sim.add_particles([[0, 0, z0]], radius=r, material=t, v=[[vx, 0, vz]])
        t0 = time.perf_counter()
        sim.step(steps)
        el = time.perf_counter() - t0
        at = sim.extract_atoms()
        w_ours, v_ours = float(at["omega"][0, 1]), at["v"][0]
    text = script("wall_impact.in", mat, dt, 0.5 * r, region_box(lo, hi), z0=z0, diameter=2 * r,
                  density=mat.density, speed=WALL_IMPACT["speed"], angle=WALL_IMPACT["angle"],
                  vx=vx, vz=vz, steps=steps)
    run = run_liggghts(text, workdir, "wall_impact", a.timeout)
    words = run.result().split()
    w_lig, vx_lig, vz_lig = float(words[2]), float(words[4]), float(words[6])
    sec, n, atoms = run.loops[-1]
    return Result("wall impact 25 deg", "w_y end [1/s]", w_ours, w_lig, steps / el, atoms * n / sec,
                  f"v after: ours ({v_ours[0]:.5f}, {v_ours[2]:.5f}) LIG ({vx_lig:.5f}, {vz_lig:.5f}) m/s")


# ---- case b: pour/settle box -------------------------------------------------------------------
