"""CPU seconds of one outcome-store record of an experiment at a chosen scale (default: the
article's, ``scale=full``), as the orchestrator would request it.

    PYTHONPATH=python python tools/bench_full_scale.py --speeds 1.0 1.5
    PYTHONPATH=python python tools/bench_full_scale.py --overrides scale=full_smoke

The request is the one ``python -m orchestrator +experiment=<experiment> <overrides>`` makes for
its first training context at each speed (one DEM thread, ``dem.threads``). Settling the
bucket fills is timed apart (it happens once per material, PSD and mass, then is cached in
``--fills``); each record is then simulated from the cached fills. CPU seconds (this process,
all threads) are the figure to use on a shared machine; wall seconds and the load average are
printed beside them. The last line is JSON.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))


def _compose(experiment: str, overrides: list[str]):
    from hydra import compose, initialize_config_dir
    import orchestrator.schema  # noqa: F401  (registers config_schema)
    from orchestrator.build import build_plan
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"+experiment={experiment}", *overrides])
    from omegaconf import OmegaConf
    return build_plan(OmegaConf.to_container(cfg, resolve=True), base_dir=ROOT)


def _settle_fills(req, fills) -> int:
    """Settle (or read) the head-mode bucket fills of ``req``, as ``run_measurement`` would;
    the number settled now (0: all cached; full mode fills at the boot, so none)."""
    from afrlift.elevator.fill import cached_fill
    from afrlift.elevator.measure import fill_mass, time_step
    if req.scene.mode != "head":
        return 0
    dt = time_step(req.material, req.psd, req.run.dt_fraction)
    return sum(bool(cached_fill(fills, req.scene, req.material, req.psd, fill_mass(req),
                                req.seed * 1000 + i, dt, req.run.threads)[1])
               for i in range(req.scene.buckets_measured))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--experiment", default="wood")
    ap.add_argument("--overrides", nargs="*", default=["scale=full"])
    ap.add_argument("--speeds", type=float, nargs="+", default=[1.0])
    ap.add_argument("--fills", default="fills", help="settled-fill cache folder")
    a = ap.parse_args(argv)
    from afrlift.control.context import ElevatorContext
    from afrlift.elevator.measure import run_measurement
    from orchestrator.adapters import StoreMeasure

    plan = _compose(a.experiment, a.overrides)
    measure = StoreMeasure.from_plan(plan)
    mat = sorted(plan.materials)[0] if not plan.training_contexts else plan.training_contexts[0].material
    ctx = plan.training_contexts[0] if plan.training_contexts else \
        ElevatorContext(mat, tuple(plan.psd.mass_fractions()), 0.5)
    rows = []
    for speed in a.speeds:
        req = measure.request(ctx, speed)
        c0, t0 = time.process_time(), time.perf_counter()
        settled = _settle_fills(req, a.fills)
        settle_cpu, settle_wall = time.process_time() - c0, time.perf_counter() - t0
        c0, t0 = time.process_time(), time.perf_counter()
        record = run_measurement(req, cache_dir=a.fills)
        cpu, wall = time.process_time() - c0, time.perf_counter() - t0
        row = {"speed": speed, "record_cpu_s": round(cpu, 2), "record_wall_s": round(wall, 2),
               "settle_cpu_s": round(settle_cpu, 2), "settle_wall_s": round(settle_wall, 2),
               "fills_settled": settled, "load_1min": round(os.getloadavg()[0], 2),
               "sim_time_s": round(record.sim_time, 3), "particle_steps": record.particle_steps,
               "fill_particles": record.extra.get("fill_particles"), "mode": req.scene.mode,
               "buckets": req.scene.buckets_measured, "slice": req.scene.slice,
               "outlet_share": round(record.outlet_share, 4)}
        print(json.dumps(row), flush=True)
        rows.append(row)
    print(json.dumps({"experiment": a.experiment, "overrides": a.overrides,
                      "dem_threads": plan.dem.threads,
                      "record_cpu_s": [r["record_cpu_s"] for r in rows]}))


if __name__ == "__main__":
    main()
