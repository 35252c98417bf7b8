"""Seconds per elevator record and particle-steps per second.

    PYTHONPATH=python python tools/bench_elevator.py                    # laptop: head, 3 buckets, slice
    PYTHONPATH=python python tools/bench_elevator.py --full-scale       # 5 buckets, full width
    PYTHONPATH=python python tools/bench_elevator.py --threads 2 --repeat 3 -- scene.buckets_measured=1

The request is the composed ``conf/`` without a scale (``~scale``: the scene, material and psd
groups as written), plus any Hydra overrides after ``--``.

Fills are settled first (cached in --fills) so the timing is of the record alone. Each timed
record prints its wall and CPU seconds (this process, all threads) and the 1-minute load
average beside it; the summary line is the median. On a shared machine the CPU seconds are
the steadier number: wall = CPU / (share of the cores this process got).

OpenMP threads wait as afrlift.dem sets it (a short spin, then sleep; docs/performance.md):
with unbounded spinning on oversubscribed cores the core ran 10x slower.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import sys
import time


ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

from afrlift.elevator.measure import run_measurement  # noqa: E402
from afrlift.pipeline.plan import request  # noqa: E402
from orchestrator.compose import compose_plan  # noqa: E402


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--material", default="wood")
    ap.add_argument("--psd", default="uniform")
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=1, help="timed records (median reported)")
    ap.add_argument("--full-scale", action="store_true")
    ap.add_argument("--fills", default="fills")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides (after --)")
    a = ap.parse_args(argv)
    scene = "elevator_full_width" if a.full_scale else "elevator"
    plan = compose_plan(["~scale", f"scene={scene}", f"psd={a.psd}", f"dem.threads={a.threads}",
                         *a.overrides], ROOT)
    req = request(plan, a.material, a.speed)
    t0 = time.perf_counter()
    run_measurement(req, cache_dir=a.fills)  # settles (or reads) the fills
    print(f"first call (incl. settling fills if not cached): {time.perf_counter() - t0:.1f} s",
          flush=True)
    walls, cpus = [], []
    for k in range(a.repeat):
        load = os.getloadavg()[0]
        c1, t1 = time.process_time(), time.perf_counter()
        rec = run_measurement(req, cache_dir=a.fills)
        wall, cpu = time.perf_counter() - t1, time.process_time() - c1
        walls.append(wall)
        cpus.append(cpu)
        print(f"  record {k}: wall {wall:.2f} s  cpu {cpu:.2f} s  load(1 min) {load:.1f}",
              flush=True)
    wall, cpu = statistics.median(walls), statistics.median(cpus)
    steps = rec.sim_time / rec.extra["dt"]
    print(f"scene={scene} material={a.material} psd={a.psd} speed={a.speed} threads={a.threads} "
          f"buckets={req.scene.buckets_measured} particles/bucket={rec.extra['fill_particles']}")
    print(f"seconds per record (median of {a.repeat}): wall {wall:.2f} s  cpu {cpu:.2f} s   "
          f"simulated: {rec.sim_time:.2f} s   dt: {rec.extra['dt']:.3g} s   steps: {steps:.0f}   "
          f"particle-steps: {rec.particle_steps:.3g}   particle-steps/s: "
          f"{rec.particle_steps / wall:.3g} (wall), {rec.particle_steps / cpu:.3g} (cpu)")
    print(f"m_o/m_i = {rec.outlet_share:.3f}  fallback = {rec.fallback_share:.3f}  "
          f"hood = {rec.hood_share:.3f}")


if __name__ == "__main__":
    main()
