"""Side by side with LIGGGHTS: the same case in our DEM core and in Debian's `liggghts`.

    PYTHONPATH=python python tools/compare_liggghts.py --quick            # a fast check
    PYTHONPATH=python python tools/compare_liggghts.py                    # the recorded figures
    PYTHONPATH=python python tools/compare_liggghts.py --cases box --box-n 50000

One line per case: case, physics figure in our core and in LIGGGHTS, particle-steps per second
in each (one thread: our core with threads=1, LIGGGHTS serial), ratio ours / LIGGGHTS.

Cases (the contact law is Hertz + tangential history in both, LIGGGHTS' mixing of Y*, G* and
damping from e; rolling friction is cdt on the full relative rotation, `torsionTorque on`):
  restitution  two spheres head-on, e = 0.2, 0.5, 0.9: measured e in each code.
  box          spheres of radius 5 mm settling in an open box from the same lattice state
               (positions and velocities written to a LIGGGHTS data file); a warm-up, then
               `--repeats` timed segments of the same number of steps, median rate; figures:
               mean height and kinetic energy at the end.
  heap         a heap poured in identical batches onto a square plate with a rim (the same STL
               mesh in both), mu_r = 0 and 0.3; figure: the angle of a straight-line fit of the
               surface profile (highest sphere top per radial bin), the same code for both.
  spin_down    two equal spheres at their SJKR equilibrium overlap, one spinning at 2 rad/s
               across the normal, tangential_reduce off and on; figure: its spin after 0.02 s.
  wall_impact  a sphere hits a plane at 1 m/s, 25 deg from the normal; figure: its spin after.
  lift         a column of spheres (the same data file) settles in an open tube (the same STL)
               on a plane; the tube is lifted at 0.25 m/s and the column collapses into a heap:
               mu_r 0.1 and 0.3, cdt and epsd2; figure: the heap's angle (radial profile fit).
  drum         spheres (the same data file) in a closed 960-triangle drum (the same STL),
               r 0.15 m x 0.10 m, turning about y at 2 pi / 3 rad/s; warm-up, then timed
               segments; figure: the angle of the bed's centre of mass from below the axis.

This file is the command line; the cases are the modules of tools/liggghts_cases/ (common,
contacts, box, heap, lift, drum), the LIGGGHTS input templates they fill in tools/liggghts/*.in.

Everything is seeded; files go under --workdir (default: a new temporary folder); the LIGGGHTS
command of each run is printed. Timings on a shared machine are noisy: the load (`uptime`)
is printed with the results.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import subprocess
import sys
import tempfile
from typing import Callable

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # numpy's BLAS threads would share the cores

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "tools"))  # liggghts_cases and dem_cases, the cases the DEM tools share

from liggghts_cases.box import case_box  # noqa: E402
from liggghts_cases.common import Result, load  # noqa: E402
from liggghts_cases.contacts import case_restitution, case_spin_down, case_wall_impact  # noqa: E402
from liggghts_cases.drum import case_drum  # noqa: E402
from liggghts_cases.heap import case_heap  # noqa: E402
from liggghts_cases.lift import case_lift  # noqa: E402

HEADER = (f"{'case':<22} {'figure':<14} {'ours':>11} {'LIGGGHTS':>11} {'ps/s ours':>11} "
          f"{'ps/s LIG':>11} {'ratio':>7} {'cpu':>7}")
# ratio: ours / LIGGGHTS of the wall-clock rates (median of the timed segments where there are
# several); cpu: the same ratio from CPU seconds of the whole run (the start-up included), which
# a busy shared machine disturbs less.


# ---- main ----------------------------------------------------------------------------------------
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="smaller N, fewer steps")
    ap.add_argument("--cases", default="restitution,spin_down,wall_impact,box,heap,lift,drum",
                    help="comma list of restitution, spin_down, wall_impact, box, heap, lift, drum")
    ap.add_argument("--box-n", default=None, help="comma list of N for the box (default 2000,10000,50000; quick 500,2000)")
    ap.add_argument("--box-steps", type=int, default=0, help="steps per timed segment (default by N)")
    ap.add_argument("--box-warmup", type=int, default=0, help="untimed steps first (default 6000, quick 3000)")
    ap.add_argument("--repeats", type=int, default=3, help="timed segments per box run (median)")
    ap.add_argument("--mu-r", default="0,0.3", help="comma list of rolling friction for the heap")
    ap.add_argument("--heap-seeds", default="7", help="comma list of seeds of the heap batches' jitter "
                    "(one heap is one realisation: its angle scatters by a few degrees)")
    ap.add_argument("--lift-mu-r", default="0.1,0.3", help="comma list of rolling friction for the lifted cylinder")
    ap.add_argument("--lift-models", default="cdt,epsd2", help="comma list of rolling models for the lifted cylinder")
    ap.add_argument("--workdir", default=None, help="where LIGGGHTS scripts and outputs go")
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds per LIGGGHTS run")
    a = ap.parse_args(argv)
    workdir = pathlib.Path(a.workdir or tempfile.mkdtemp(prefix="afrlift_vs_liggghts_"))
    workdir.mkdir(parents=True, exist_ok=True)
    print(f"workdir {workdir}; LIGGGHTS: {subprocess.run(['liggghts', '-h'], capture_output=True, text=True).stdout.splitlines()[0]}")
    cases = [c.strip() for c in a.cases.split(",") if c.strip()]
    jobs: list[tuple[str, Callable[[], Result]]] = []
    if "restitution" in cases:
        jobs += [(f"restitution {e}", (lambda e=e: case_restitution(e, workdir, a))) for e in (0.2, 0.5, 0.9)]
    if "spin_down" in cases:
        jobs += [(f"spin-down reduce {r}", (lambda r=r: case_spin_down(r, workdir, a))) for r in (False, True)]
    if "wall_impact" in cases:
        jobs.append(("wall impact", lambda: case_wall_impact(workdir, a)))
    if "box" in cases:
        ns = [int(n) for n in (a.box_n or ("500,2000" if a.quick else "2000,10000,50000")).split(",")]
        jobs += [(f"box {n}", (lambda n=n: case_box(n, workdir, a))) for n in ns]
    if "lift" in cases:
        jobs += [(f"lift {m} {mod}", (lambda m=float(m), mod=mod: case_lift(m, mod, workdir, a)))
                 for m in a.lift_mu_r.split(",") for mod in a.lift_models.split(",")]
    if "drum" in cases:
        jobs.append(("drum", lambda: case_drum(workdir, a)))
    if "heap" in cases:
        jobs += [(f"heap {m} seed {sd}", (lambda m=float(m), sd=int(sd): case_heap(m, workdir, a, sd)))
                 for m in a.mu_r.split(",") for sd in a.heap_seeds.split(",")]
    results = []
    for name, job in jobs:
        before = load()
        print(f"[{name}] load {before}", flush=True)
        res = job()
        res.note += f" [load {before}->{load()}]"
        print(res.line(), flush=True)
        results.append(res)
    print("\n" + HEADER)
    for res in results:
        print(res.line())
    print(f"uptime: {subprocess.run(['uptime'], capture_output=True, text=True).stdout.strip()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
