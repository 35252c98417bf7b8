"""Stage ``fill``: simulate every record a later stage needs that the outcome store lacks.

``run(inputs, config, cache, execute=None)`` takes the list of measurement requests and an
*executor*, a function ``(requests, store_root, workers, progress) -> iterable of (request,
record)`` that measures them; records the store does not hold yet are written by this stage
(the driver), so an executor may run them anywhere. :data:`EXECUTORS` names the available ones,
``fill.backend`` picks one (``processes``: a local process pool, one DEM thread each, workers
writing the store under its per-key locks); ``execute`` given here wins.
"""
from __future__ import annotations

import logging
import multiprocessing as mp
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Callable, Iterable, Iterator, Sequence

import numpy as np

from afrlift._parent_watch import watch_parent
from afrlift.elevator import MeasurementRequest, OutcomeStore, RunRecord
from afrlift.pipeline.cache import Cache
from afrlift.pipeline.configs import FillConfig
from afrlift.pipeline.plan import Plan, measure, sweep_context, sweep_states, train_states
from afrlift.pipeline.progress import bar
from afrlift.pipeline.results import StageResult

NAME = "fill"
log = logging.getLogger("afrlift.pipeline")

Executor = Callable[[Sequence[MeasurementRequest], str, FillConfig, bool],
                    Iterable[tuple[MeasurementRequest, RunRecord]]]
"""``execute(requests, store_root, config, progress)`` yields each request with its record."""


@dataclass(frozen=True)
class FillInputs:
    requests: tuple[MeasurementRequest, ...]
    """Every request the later stages will make (duplicates are measured once)."""
    progress: bool = False


@dataclass(frozen=True)
class FillResult(StageResult):
    states: int
    """Distinct requests."""
    cached: int
    """Of them, already in the store."""
    simulated: int
    wall_s: float
    record_wall_s_mean: float
    """Mean simulation wall time of the records simulated (nan if none)."""


def _measure_in_store(request: MeasurementRequest, store_root: str) -> tuple[MeasurementRequest, RunRecord]:
    try:
        return request, OutcomeStore(store_root).get_or_run(request)
    except Exception as exc:  # library exceptions need not pickle (DemError does not): re-raise as text
        raise RuntimeError(f"measurement of {request.material.name} at {request.speed} m/s failed: "
                           f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}") from None


def execute_in_processes(requests: Sequence[MeasurementRequest], store_root: str, config: FillConfig,
                         progress: bool = False) -> Iterator[tuple[MeasurementRequest, RunRecord]]:
    """Measure ``requests`` in ``config.workers`` spawned processes (in this one when 1)."""
    workers = min(config.workers, len(requests))
    if workers <= 1:
        for r in bar(requests, progress, desc="fill outcome store", unit="record"):
            yield _measure_in_store(r, store_root)
        return
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"),
                             initializer=watch_parent) as pool:
        futs = [pool.submit(_measure_in_store, r, store_root) for r in requests]
        for f in bar(as_completed(futs), progress, total=len(futs), desc="fill outcome store",
                     unit="record"):
            yield f.result()


def execute_on_ray(requests: Sequence[MeasurementRequest], store_root: str, config: FillConfig,
                   progress: bool = False) -> Iterator[tuple[MeasurementRequest, RunRecord]]:
    """Measure ``requests`` as Ray tasks (``afrlift.elevator.ray_runner``), one per record,
    each asking for its ``dem.threads`` CPUs; a local Ray gets ``workers`` x threads CPUs."""
    from afrlift.elevator.ray_runner import MeasureOnNode, simulate_on_ray
    threads = max(r.dem.threads for r in requests)
    runs = simulate_on_ray(list(requests), MeasureOnNode(str(OutcomeStore(store_root).fill_dir)),
                           address=config.ray_address, cpus_per_task=threads,
                           max_retries=config.ray_max_retries, num_cpus=config.workers * threads)
    yield from bar(runs, progress, total=len(requests), desc="fill outcome store (ray)", unit="record")


EXECUTORS: dict[str, Executor] = {"local": execute_in_processes, "ray": execute_on_ray}
"""Executors by ``fill.backend`` name (afrlift.pipeline.configs.FILL_BACKENDS)."""


def run(inputs: FillInputs, config: FillConfig, cache: Cache, execute: Executor | None = None) -> FillResult:
    execute = execute if execute is not None else EXECUTORS[config.backend]
    store = cache.store
    unique: dict[str, MeasurementRequest] = {}
    for r in inputs.requests:
        unique.setdefault(r.key(), r)
    missing = [r for r in unique.values() if r not in store]
    missing.sort(key=lambda r: r.speed)            # slow (low-speed, full-bucket) records first
    log.info("fill: %d states needed, %d in the store, %d to simulate with %d workers",
             len(unique), len(unique) - len(missing), len(missing), config.workers)
    t0 = time.perf_counter()
    walls = []
    if missing:
        for request, record in execute(missing, str(cache.store_root), config, inputs.progress):
            store.put_new(request, record)     # the first writer wins: a stored record never changes
            walls.append(record.wall_seconds)
    out = FillResult(states=len(unique), cached=len(unique) - len(missing), simulated=len(missing),
                     wall_s=time.perf_counter() - t0,
                     record_wall_s_mean=float(np.mean(walls)) if walls else float("nan"))
    log.info("fill: done in %.1f s (%d simulated)", out.wall_s, out.simulated)
    return out


def needs(plan: Plan) -> tuple[str, ...]:
    return ()


def inputs_for(plan: Plan, done: dict) -> tuple[FillInputs, FillConfig]:
    """Every state the plan's later stages read: the training grid, the evaluation sweeps,
    the Appendix A speeds."""
    states = []
    later = set(plan.stages) - {"fill", "report"}
    if not later:          # stages=[fill]: pre-fill the store for the experiment's training and evaluation
        later = {"dataset", "segmenter", "a3c", "evaluate"}
    if plan.fill.train_grid and ({"dataset", "segmenter", "a3c", "evaluate"} & later):
        states += train_states(plan)
    if plan.fill.eval_sweeps and "evaluate" in later:
        for s in plan.scenarios:
            states += sweep_states(plan, s.context)
    if "sweep" in plan.stages:
        states += [(sweep_context(plan), float(v)) for v in plan.sweep.speeds]
    m = measure(plan)
    return FillInputs(tuple(m.request(c, v) for c, v in states), plan.progress), plan.fill
