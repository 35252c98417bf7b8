"""Throughput of our DEM core (particle-steps per second) on the pour/settle box of
tools/compare_liggghts.py (spheres of radius 5 mm, E = 5e6 Pa, nu = 0.3, e = 0.4, mu = 0.5,
rho = 700 kg/m^3, Hertz + tangential history, dt = 5e-5 s, skin 2.5 mm), 1 and 2 threads.

    PYTHONPATH=python python tools/bench_dem.py                    # N = 2000, 10000, 50000
    PYTHONPATH=python python tools/bench_dem.py --n 2000 --warmup 2000 --steps 200

One simulation per N: an untimed warm-up (the lattice falls and packs), then timed segments
of --steps steps alternating 1 and 2 threads (--repeats each, so a change of machine load
hits both alike); the median of each is reported with the load average beside it. No asserts:
the machine is shared and the numbers are noisy. The wait policy decides the 2-thread figure:
afrlift.dem sets GOMP_SPINCOUNT=5000 (a short spin, then sleep) unless OMP_WAIT_POLICY or
GOMP_SPINCOUNT is set; libgomp's own default (300 000 spins) was measured 50x slower than one
thread on oversubscribed cores, OMP_WAIT_POLICY=passive 1.5x instead of 1.9x on idle ones
(docs/performance.md).
"""
from __future__ import annotations

import argparse
import math
import os
import pathlib
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # numpy's BLAS threads would share the cores
import numpy as np  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "tools"))  # dem_cases, the cases the DEM tools share

from afrlift.dem import Material, Simulation  # noqa: E402
from dem_cases import BOX_LAYERS, BOX_RADIUS, BOX_SPACING, box_state  # noqa: E402,F401
from afrlift.dem._library import lib  # noqa: E402

GRAVITY = 9.81
# The settling box of tools/dem_cases.py (shared with the other DEM tool).
WOOD = Material(young=5e6, poisson=0.3, density=700.0, restitution=0.4, friction=0.5)


def load() -> float:
    return float(open("/proc/loadavg").read().split()[0])


def bench(n: int, warmup: int, steps: int, repeats: int, threads=(1, 2), seed: int = 1):
    """Returns {threads: [rates]}, {threads: [CPU seconds per particle-step]} (all threads of
    the process) and the load averages seen, for one N."""
    width, x, v = box_state(n, seed)
    lo, hi = (-0.01, -0.01, -0.01), (width + 0.01, width + 0.01, x[:, 2].max() + 0.1)
    rates = {t: [] for t in threads}
    cpu = {t: [] for t in threads}
    loads = []
    with Simulation(dt=5e-5, gravity=(0, 0, -GRAVITY), domain=(lo, hi), threads=max(threads),
                    skin=0.5 * BOX_RADIUS) as sim:
        t = sim.add_material(WOOD)
        for point, normal in (((0, 0, 0), (1, 0, 0)), ((width, 0, 0), (-1, 0, 0)),
                              ((0, 0, 0), (0, 1, 0)), ((0, width, 0), (0, -1, 0)),
                              ((0, 0, 0), (0, 0, 1))):
            sim.add_plane(point, normal, t)
        sim.add_particles(x, radius=BOX_RADIUS, material=t, v=v)
        # the thread count of a live simulation (results do not depend on it); the warm-up
        # runs on one thread, which is the faster on an oversubscribed machine
        sim._call(lib.dem_set_threads, 1)
        sim.step(warmup)
        for _ in range(repeats):
            for th in threads:
                sim._call(lib.dem_set_threads, int(th))
                loads.append(load())
                t0, c0 = time.perf_counter(), time.process_time()
                sim.step(steps)
                work = sim.get_natoms() * steps
                rates[th].append(work / (time.perf_counter() - t0))
                cpu[th].append((time.process_time() - c0) / work)
    return rates, cpu, loads


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", default="2000,10000,50000", help="comma list of particle counts")
    ap.add_argument("--warmup", type=int, default=6000, help="untimed steps first (0.3 s)")
    ap.add_argument("--steps", type=int, default=0, help="steps per timed segment (default 1000, 400 above 10000)")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args(argv)
    rows = []
    for n in (int(s) for s in a.n.split(",")):
        steps = a.steps or (1000 if n <= 10000 else 400)
        t0 = time.perf_counter()
        rates, cpu, loads = bench(n, a.warmup, steps, a.repeats)
        r1, r2 = float(np.median(rates[1])), float(np.median(rates[2]))
        # 2 x (CPU per particle-step on 1 thread) / (on 2 threads): the speed-up two free cores
        # would give if the threads never waited for each other (an upper bound)
        bound = 2.0 * float(np.median(cpu[1])) / float(np.median(cpu[2]))
        rows.append((n, r1, r2, r2 / r1, bound, min(loads), max(loads)))
        print(f"N={n}: 1 thread {[f'{r:.3g}' for r in rates[1]]}, 2 threads "
              f"{[f'{r:.3g}' for r in rates[2]]} ({time.perf_counter() - t0:.0f} s)", flush=True)
    print(f"\n{'N':>7} {'ps/s 1 thread':>14} {'ps/s 2 threads':>15} {'2T/1T':>7} {'cpu bound':>10} "
          f"{'load (1 min)':>14}")
    for n, r1, r2, ratio, bound, lmin, lmax in rows:
        print(f"{n:>7} {r1:>14.3g} {r2:>15.3g} {ratio:>7.2f} {bound:>10.2f} {lmin:>6.2f}..{lmax:<6.2f}")
    print("2T/1T: wall-clock speed-up; cpu bound: 2 x CPU per particle-step on 1 thread / on 2 "
          "threads (what two idle cores would give at best)")
    print(f"medians of {a.repeats} segments; nproc = {os.cpu_count()}; "
          f"OMP_WAIT_POLICY = {os.environ.get('OMP_WAIT_POLICY', '(unset)')}, GOMP_SPINCOUNT = "
          f"{os.environ.get('GOMP_SPINCOUNT', '(unset)')}; "
          f"loadavg: {open('/proc/loadavg').read().strip()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
