"""Seconds per elevator record and particle-steps per second.

    PYTHONPATH=python python tools/bench_elevator.py                    # laptop: head, 3 buckets, slice
    PYTHONPATH=python python tools/bench_elevator.py --full-scale       # 5 buckets, full width

Fills are settled first (cached in --fills) so the timing is of the record alone.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

import yaml  # noqa: E402

from afrlift.elevator import (PSD, MaterialConfig, MeasurementRequest, RunConfig,  # noqa: E402
                              SceneConfig)
from afrlift.elevator.measure import run_measurement  # noqa: E402


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--material", default="wood")
    ap.add_argument("--psd", default="uniform")
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--full-scale", action="store_true")
    ap.add_argument("--fills", default="fills")
    a = ap.parse_args(argv)
    conf = ROOT / "conf"
    scene = "elevator_full_width" if a.full_scale else "elevator"
    req = MeasurementRequest(
        scene=SceneConfig.from_dict(yaml.safe_load((conf / "scene" / f"{scene}.yaml").read_text())),
        material=MaterialConfig.from_dict(yaml.safe_load((conf / "material" / f"{a.material}.yaml").read_text())),
        psd=PSD.from_dict(yaml.safe_load((conf / "psd" / f"{a.psd}.yaml").read_text())),
        speed=a.speed, run=RunConfig(threads=a.threads))
    t0 = time.perf_counter()
    run_measurement(req, cache_dir=a.fills)  # settles (or reads) the fills
    t1 = time.perf_counter()
    rec = run_measurement(req, cache_dir=a.fills)
    t2 = time.perf_counter()
    print(f"scene={scene} material={a.material} speed={a.speed} threads={a.threads} "
          f"buckets={req.scene.buckets_measured} particles/bucket={rec.extra['fill_particles']}")
    print(f"first call (incl. settling fills if not cached): {t1 - t0:.1f} s")
    print(f"seconds per record: {t2 - t1:.2f} s   simulated: {rec.sim_time:.2f} s   "
          f"steps: {rec.sim_time / rec.extra['dt']:.0f}   particle-steps: {rec.particle_steps:.3g}   "
          f"particle-steps/s: {rec.particle_steps / (t2 - t1):.3g}")
    print(f"m_o/m_i = {rec.outlet_share:.3f}  fallback = {rec.fallback_share:.3f}")


if __name__ == "__main__":
    main()
