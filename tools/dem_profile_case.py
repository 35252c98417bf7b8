"""A comparison case of tools/compare_liggghts.py run for a profiler: untimed steps first, then
the profiled ones, with callgrind's instrumentation switched on between them when asked.

    valgrind --tool=callgrind --instr-atstart=no \\
        python tools/dem_profile_case.py box --warmup 0 --steps 3000 --callgrind
    valgrind --tool=callgrind --instr-atstart=no \\
        python tools/dem_profile_case.py heap --mu-r 0.3 --warmup 0 --steps 2000 --callgrind
    perf record -e cpu-clock python tools/dem_profile_case.py box --n 10000 --warmup 3000 --steps 600

Cases: ``box`` (the settling box of --n spheres, five planes, Hertz with tangential history) and
``heap`` (the quick heap: the batches are poured first, then --warmup and --steps of its
settling on the meshed plate). One thread. Prints the neighbour builds and the pairs of the
profiled steps.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import subprocess
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "python"))
sys.path.insert(0, str(HERE))  # liggghts_cases and dem_cases, the cases the DEM tools share

from afrlift.dem import Simulation  # noqa: E402
from dem_cases import BOX_RADIUS, box_state  # noqa: E402
from liggghts_cases.common import GRAVITY, Mat  # noqa: E402
from liggghts_cases.heap import HEAP_RADIUS, heap_batches, heap_setup, plate_mesh  # noqa: E402


def box(sim_steps, n: int) -> None:
    mat = Mat()
    width, x, v = box_state(n, 1)
    lo, hi = (-0.01, -0.01, -0.01), (width + 0.01, width + 0.01, x[:, 2].max() + 0.1)
    with Simulation(dt=5e-5, gravity=(0, 0, -GRAVITY), domain=(lo, hi), threads=1,
                    skin=0.5 * BOX_RADIUS) as sim:
        t = sim.add_material(mat.ours())
        for p, normal in (((0, 0, 0), (1, 0, 0)), ((width, 0, 0), (-1, 0, 0)), ((0, 0, 0), (0, 1, 0)),
                          ((0, width, 0), (0, -1, 0)), ((0, 0, 0), (0, 0, 1))):
            sim.add_plane(p, normal, t)
        sim.add_particles(x, radius=BOX_RADIUS, material=t, v=v)
        sim_steps(sim)


def heap(sim_steps, mu_r: float) -> None:
    s = heap_setup(True)
    v, t = plate_mesh(s)
    span = s.half_width + 0.1
    lo, hi = (-span, -span, -0.08), (span, span, s.release + 0.1)
    with Simulation(dt=s.dt, gravity=(0, 0, -GRAVITY), domain=(lo, hi), threads=1,
                    skin=0.5 * HEAP_RADIUS) as sim:
        typ = sim.add_material(Mat(rolling_friction=mu_r).ours())
        sim.add_mesh(v, t, typ)
        w = 0.01  # the sinks of liggghts_cases.heap.run_heap_ours
        sim.add_sink((lo[0], lo[1], lo[2]), (hi[0], hi[1], -0.05))
        sim.add_sink((lo[0], lo[1], lo[2]), (lo[0] + w, hi[1], hi[2]))
        sim.add_sink((hi[0] - w, lo[1], lo[2]), (hi[0], hi[1], hi[2]))
        sim.add_sink((lo[0], lo[1], lo[2]), (hi[0], lo[1] + w, hi[2]))
        sim.add_sink((lo[0], hi[1] - w, lo[2]), (hi[0], hi[1], hi[2]))
        for b in heap_batches(s, 7):
            sim.add_particles(b, radius=HEAP_RADIUS, material=typ,
                              v=np.tile([0.0, 0.0, -s.v0], (len(b), 1)))
            sim.step(s.batch_steps)
        sim_steps(sim)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", choices=["box", "heap"])
    ap.add_argument("--n", type=int, default=2000, help="box: spheres")
    ap.add_argument("--mu-r", type=float, default=0.0, help="heap: rolling friction (cdt)")
    ap.add_argument("--warmup", type=int, default=0, help="steps before the profiled ones")
    ap.add_argument("--steps", type=int, default=3000, help="profiled steps")
    ap.add_argument("--callgrind", action="store_true",
                    help="switch callgrind's instrumentation on after the warm-up (callgrind_control -i on)")
    a = ap.parse_args(argv)

    def sim_steps(sim) -> None:
        sim.step(a.warmup)
        b0 = sim.extract_variable("neighbor_builds")
        if a.callgrind:
            subprocess.run(["callgrind_control", "-i", "on", str(os.getpid())], check=True,
                           capture_output=True)
        sim.step(a.steps)
        print(f"natoms {sim.get_natoms()} builds {sim.extract_variable('neighbor_builds') - b0:.0f} "
              f"pairs {sim.extract_variable('pairs'):.0f}")

    if a.case == "box":
        box(sim_steps, a.n)
    else:
        heap(sim_steps, a.mu_r)
    return 0


if __name__ == "__main__":
    sys.exit(main())
