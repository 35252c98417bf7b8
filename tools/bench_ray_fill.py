"""Records per second of the outcome-store fill: the local process pool against Ray.

    PYTHONPATH=python python tools/bench_ray_fill.py                  # 8 laptop records, 2 CPUs
    PYTHONPATH=python python tools/bench_ray_fill.py --records 6 --repeat 3 --workers 2

Both backends simulate the same records of ``+experiment=wood`` (the first ``--records`` speeds
of its grid; override the scale with ``--overrides``) into fresh stores, from bucket fills
settled once beforehand, with ``--workers`` processes (local: a spawn ``ProcessPoolExecutor``
running ``OutcomeStore.get_or_run``, as ``fill.workers``; Ray: a local instance with that many
CPUs, one task per record, the driver writing the store, as ``fill.backend=ray``). The two
alternate, ``--repeat`` times. Each line gives the wall seconds from the pool's (or Ray's)
start to the last record stored, records per second, and the 1-minute load average; Ray's
also without its start-up (``ray.init``, paid once per fill); and the CPU seconds of the whole
process tree (driver, pool workers; Ray's GCS, raylet and workers) with records per CPU
second, the figure that a loaded machine does not distort: on two free cores the wall time is
about that CPU time over two. The last line is JSON with the medians and the ratios Ray / local.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import pathlib
import shutil
import statistics
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))


def _requests(experiment: str, overrides: list[str], n: int):
    from hydra import compose, initialize_config_dir
    import orchestrator.schema  # noqa: F401  (registers config_schema)
    from orchestrator.adapters import StoreMeasure
    from orchestrator.build import build_plan
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"+experiment={experiment}", *overrides])
    from omegaconf import OmegaConf
    plan = build_plan(OmegaConf.to_container(cfg, resolve=True), base_dir=ROOT)
    measure = StoreMeasure.from_plan(plan)
    ctx = plan.training_contexts[0]
    grid = list(plan.env.grid())
    step = max(1, len(grid) // n)
    return [measure.request(ctx, float(v)) for v in grid[::step][:n]]


def _settle(requests, fills: pathlib.Path) -> None:
    from afrlift.elevator.fill import cached_fill
    from afrlift.elevator.measure import fill_mass, time_step
    for req in requests:
        if req.scene.mode == "head":
            dt = time_step(req.material, req.psd, req.run.dt_fraction)
            for i in range(req.scene.buckets_measured):
                cached_fill(fills, req.scene, req.material, req.psd, fill_mass(req),
                            req.seed * 1000 + i, dt, req.run.threads)


def _get_or_run(root: str, request) -> str:
    from afrlift.elevator import OutcomeStore
    return OutcomeStore(root).get_or_run(request).key


def _fresh_store(base: pathlib.Path, name: str, fills: pathlib.Path) -> pathlib.Path:
    root = base / name
    shutil.rmtree(root, ignore_errors=True)
    shutil.copytree(fills, root / "fills")
    return root


def _children_cpu() -> float:
    """CPU seconds (user + system) of every live descendant of this process (pool workers;
    Ray's GCS, raylet and workers, which a local ``ray.init`` starts as descendants), read from
    /proc (Linux)."""
    tick = os.sysconf("SC_CLK_TCK")
    parent, cpu = {}, {}
    for d in pathlib.Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parent[int(d.name)] = int(fields[1])
        cpu[int(d.name)] = (int(fields[11]) + int(fields[12])) / tick
    me, total = os.getpid(), 0.0
    for pid in cpu:
        p = parent.get(pid)
        while p and p != me:
            p = parent.get(p)
        if p == me:
            total += cpu[pid]
    return total


def run_local(requests, root: pathlib.Path, workers: int) -> dict:
    t0, c0 = time.perf_counter(), time.process_time()
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
        list(pool.map(_get_or_run, [str(root)] * len(requests), requests))
        cpu = time.process_time() - c0 + _children_cpu()
    wall = time.perf_counter() - t0
    return {"backend": "local", "wall_s": round(wall, 2), "records_per_s": len(requests) / wall,
            "cpu_s": round(cpu, 2), "records_per_cpu_s": len(requests) / cpu}


def run_ray(requests, root: pathlib.Path, workers: int) -> dict:
    import ray
    from afrlift.elevator import OutcomeStore
    from afrlift.elevator.ray_runner import MeasureOnNode, connect, simulate_on_ray
    store = OutcomeStore(root)
    t0, c0 = time.perf_counter(), time.process_time()
    connect("", num_cpus=workers)
    t1 = time.perf_counter()
    try:
        for req, record in simulate_on_ray(requests, MeasureOnNode(str(store.fill_dir)),
                                           cpus_per_task=1):
            store.put_new(req, record)
    finally:
        t2 = time.perf_counter()
        cpu = time.process_time() - c0 + _children_cpu()
        ray.shutdown()
    wall = t2 - t0
    return {"backend": "ray", "wall_s": round(wall, 2), "records_per_s": len(requests) / wall,
            "cpu_s": round(cpu, 2), "records_per_cpu_s": len(requests) / cpu,
            "init_s": round(t1 - t0, 2), "records_per_s_after_init": len(requests) / (t2 - t1)}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--experiment", default="wood")
    ap.add_argument("--overrides", nargs="*", default=[])
    ap.add_argument("--records", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--workdir", default=None, help="folder for the stores (default: a temporary one)")
    a = ap.parse_args(argv)
    base = pathlib.Path(a.workdir or tempfile.mkdtemp(prefix="bench_ray_fill."))
    requests = _requests(a.experiment, a.overrides, a.records)
    fills = base / "fills"
    t0 = time.perf_counter()
    _settle(requests, fills)
    print(f"{len(requests)} records at {[r.speed for r in requests]} m/s; fills settled in "
          f"{time.perf_counter() - t0:.1f} s", flush=True)
    rows = []
    for k in range(a.repeat):
        order = (run_local, run_ray) if k % 2 == 0 else (run_ray, run_local)
        for fn in order:
            root = _fresh_store(base, f"{fn.__name__}_{k}", fills)
            row = {**fn(requests, root, a.workers), "repeat": k,
                   "load_1min": round(os.getloadavg()[0], 2)}
            print(json.dumps(row), flush=True)
            rows.append(row)
    med = {b: statistics.median(r["records_per_s"] for r in rows if r["backend"] == b)
           for b in ("local", "ray")}
    after = statistics.median(r["records_per_s_after_init"] for r in rows if r["backend"] == "ray")
    per_cpu = {b: statistics.median(r["records_per_cpu_s"] for r in rows if r["backend"] == b)
               for b in ("local", "ray")}
    print(json.dumps({"records": len(requests), "workers": a.workers, "repeat": a.repeat,
                      "local_records_per_s": round(med["local"], 4),
                      "ray_records_per_s": round(med["ray"], 4),
                      "ray_over_local": round(med["ray"] / med["local"], 3),
                      "ray_over_local_after_init": round(after / med["local"], 3),
                      "ray_over_local_per_cpu_s": round(per_cpu["ray"] / per_cpu["local"], 3)}))
    if a.workdir is None:
        shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()
