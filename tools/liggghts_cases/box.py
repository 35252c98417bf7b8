"""The settling box: spheres from the lattice of tools/dem_cases.py in an open box of planes."""
from __future__ import annotations

import pathlib
import time

from afrlift.dem import Simulation
from dem_cases import BOX_RADIUS, box_state
from liggghts_cases.common import GRAVITY, Mat, Result, median_rate, run_liggghts, script, write_data


def box_steps(n: int, a) -> int:
    if a.box_steps:
        return a.box_steps
    return 200 if a.quick else (1000 if n <= 10000 else 400)


def box_warmup(a) -> int:
    """Untimed steps first, so the timed ones are of a packed, settling bed (0.3 s: the
    lattice has fallen and compacted; every sphere has contacts)."""
    if a.box_warmup:
        return a.box_warmup
    return 3000 if a.quick else 6000


def run_box_ours(n: int, threads: int, warmup: int, steps: int, repeats: int, seed: int = 1):
    """Our core on the box case; returns (wall-clock rates of the timed segments, mean z,
    ke_trans, particle-steps per CPU second of the whole run)."""
    mat = Mat()
    width, x, v = box_state(n, seed)
    lo, hi = (-0.01, -0.01, -0.01), (width + 0.01, width + 0.01, x[:, 2].max() + 0.1)
    with Simulation(dt=5e-5, gravity=(0, 0, -GRAVITY), domain=(lo, hi), threads=threads,
                    skin=0.5 * BOX_RADIUS) as sim:
        c0 = time.process_time()
        t = sim.add_material(mat.ours())
        sim.add_plane((0, 0, 0), (1, 0, 0), t)
        sim.add_plane((width, 0, 0), (-1, 0, 0), t)
        sim.add_plane((0, 0, 0), (0, 1, 0), t)
        sim.add_plane((0, width, 0), (0, -1, 0), t)
        sim.add_plane((0, 0, 0), (0, 0, 1), t)
        sim.add_particles(x, radius=BOX_RADIUS, material=t, v=v)
        sim.step(warmup)
        rates = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            sim.step(steps)
            rates.append(sim.get_natoms() * steps / (time.perf_counter() - t0))
        cpu = n * (warmup + repeats * steps) / (time.process_time() - c0)
        at = sim.extract_atoms()
        return rates, float(at["x"][:, 2].mean()), sim.extract_variable("ke_trans"), cpu


def case_box(n: int, workdir: pathlib.Path, a) -> Result:
    steps, warmup = box_steps(n, a), box_warmup(a)
    rates, z_ours, ke_ours, cpu_ours = run_box_ours(n, 1, warmup, steps, a.repeats)
    mat = Mat()
    width, x, v = box_state(n, 1)
    lo, hi = (-0.01, -0.01, -0.01), (width + 0.01, width + 0.01, x[:, 2].max() + 0.1)
    data = workdir / f"box_{n}.data"
    write_data(data, x, v, BOX_RADIUS, mat.density, lo, hi)
    timed = "\n".join([f"run             {steps}"] * a.repeats)
    text = script("box.in", mat, 5e-5, 0.5 * BOX_RADIUS, f"read_data       {data.name}",
                  width=width, warmup=warmup, steps=steps, repeats=a.repeats, timed_runs=timed)
    run = run_liggghts(text, workdir, f"box_{n}", a.timeout)
    words = run.result().split()
    z_lig, ke_lig = float(words[4]), float(words[6])
    lig_rates = [atoms * s / sec for sec, s, atoms in run.loops[1:]]
    t_end = (warmup + a.repeats * steps) * 5e-5
    return Result(f"box N={n}", "mean z [m]", z_ours, z_lig, median_rate(rates),
                  median_rate(lig_rates),
                  f"t={t_end:.3g}s ke ours {ke_ours:.3g} LIG {ke_lig:.3g} J; "
                  f"rates ours {[f'{r:.3g}' for r in rates]} LIG {[f'{r:.3g}' for r in lig_rates]}",
                  cpu_ours=cpu_ours, cpu_lig=n * (warmup + a.repeats * steps) / run.cpu)

