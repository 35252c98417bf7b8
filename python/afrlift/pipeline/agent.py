"""Stage ``a3c`` (the agent): A3C on the environment served by the outcome store and the
masks (Table 2).

Cached by everything that changes what the agent experiences (its config less bookkeeping, the
env, the contexts, the measurement's scene, materials, numerics, seed and radii, the masks'
key); training resumes from its checkpoint. The masks of every training state are computed
first, so the worker processes only read them.
"""
from __future__ import annotations

import dataclasses
import functools
import json
import logging
import pathlib
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from afrlift._cache_files import read_json, read_or_missing
from afrlift.control import ElevatorContext, EnvConfig
from afrlift.control.a3c_config import A3CConfig
from afrlift.elevator import StoreMeasure
from afrlift.pipeline.cache import Cache
from afrlift.pipeline.plan import Plan, measure, reward_masks, train_states
from afrlift.pipeline.progress import bar
from afrlift.pipeline.results import StageResult
from afrlift.vision.record_frames import RecordMasks

NAME = "a3c"
log = logging.getLogger("afrlift.pipeline")

A3C_NON_RESULT_KEYS = ("run_name", "log_every_step", "checkpoint_every", "lock_timeout_s",
                       "max_restarts", "start_method", "tensorboard", "trainings")
"""A3CConfig fields that are not part of a training's key (``trainings`` counts trainings, each
keyed by its own seed)."""


@dataclass(frozen=True)
class AgentInputs:
    measure: StoreMeasure
    masks: RecordMasks
    """The masks the reward sees."""
    contexts: Any
    """The training-context sampler."""
    mask_states: tuple[tuple[ElevatorContext, float], ...]
    """States whose masks are computed before training (those in the store)."""
    experiment: str = "default"
    """Names the training run when ``a3c.run_name`` is empty."""
    progress: bool = False
    validation_contexts: tuple[ElevatorContext, ...] = ()
    """The training contexts that score the snapshots (``a3c.snapshot_every``)."""
    success_ratio: float = 0.95
    """``reward.success_ratio``: the outlet share of a feasible state."""


@dataclass(frozen=True)
class AgentConfig:
    a3c: A3CConfig
    env: EnvConfig


@dataclass(frozen=True)
class AgentResult(StageResult):
    key: str
    dir: str
    """The training directory (model.pt, steps.csv, episodes.csv, summary.json, ...)."""
    cached: bool
    summary: dict
    """The trainer's summary.json (episodes, env steps, optimizer steps, distinct states, ...)."""
    masks_key: str
    masks_precomputed: int
    train_success_last20pct: float
    wall_s: float
    selected: str = ""
    """The snapshot the evaluation plays (``a3c.snapshot_every``); empty: the final weights."""
    selection: tuple = ()
    """Every snapshot's validation score: ``{"episode", "path", "score"}``."""
    trainings: tuple = ()
    """Each training (``a3c.trainings``): seed, key, dir, cached, selected, best_score."""

    @property
    def selected_snapshot(self) -> dict | None:
        """The ``selection`` entry of the snapshot played (None without selection)."""
        name = pathlib.Path(self.selected).name
        return next((x for x in self.selection if pathlib.Path(x["path"]).name == name), None) \
            if self.selected else None

    @property
    def model_path(self) -> pathlib.Path:
        return pathlib.Path(self.selected) if self.selected else pathlib.Path(self.dir) / "model.pt"


def experience(measure: StoreMeasure, masks: RecordMasks, contexts, env: EnvConfig) -> dict:
    """What determines what an agent experiences in the environment (part of an agent's key):
    the env, the contexts, the measurement's scene, materials, numerics, seed and radii, the
    masks' key."""
    m = measure
    return {"env": dataclasses.asdict(env), "contexts": repr(contexts),
            "measure": {"scene": m.scene.to_dict(),
                        "materials": {k: mat.to_dict() for k, mat in m.materials},
                        "dem": dataclasses.asdict(m.dem), "seed": m.seed, "radii": list(m.radii)},
            "masks": masks.key}


def agent_key(inputs: AgentInputs, config: AgentConfig, cache: Cache) -> str:
    a3c = {k: v for k, v in config.a3c.to_dict().items() if k not in A3C_NON_RESULT_KEYS}
    return cache.key({"a3c": a3c, **experience(inputs.measure, inputs.masks, inputs.contexts, config.env),
                      "v": 1})


def _success_share(episodes_csv: pathlib.Path) -> float:
    from afrlift.control.logs import read_csv
    eps = read_csv(episodes_csv) if episodes_csv.exists() else []
    last = eps[-max(1, len(eps) // 5):]
    return float(np.mean([r["success"] in ("True", "1", "true") for r in last])) if last else float("nan")


def run(inputs: AgentInputs, config: AgentConfig, cache: Cache) -> AgentResult:
    from afrlift.control import EnvFactory
    t0 = time.perf_counter()
    n_masks = 0
    for ctx, v in bar(inputs.mask_states, inputs.progress, desc=f"masks ({inputs.masks.source})",
                      unit="record", leave=False):
        if inputs.measure.cached(ctx, v):
            inputs.masks(inputs.measure(ctx, v))
            n_masks += 1
    factory = EnvFactory(inputs.measure, inputs.masks, inputs.contexts, config.env)
    a3c = config.a3c
    runs = [_train(inputs, dataclasses.replace(config, a3c=dataclasses.replace(a3c, seed=a3c.seed + k)),
                   cache, factory) for k in range(a3c.trainings)]
    # the training whose best snapshot scores highest (the first of equal ones)
    best = max(range(len(runs)), key=lambda k: (_best_score(runs[k], 0.0), -k))
    r = runs[best]
    out = AgentResult(key=r["key"], dir=str(r["dir"]), cached=all(x["cached"] for x in runs),
                      summary=r["summary"], masks_key=inputs.masks.key, masks_precomputed=n_masks,
                      train_success_last20pct=_success_share(r["dir"] / "episodes.csv"),
                      wall_s=time.perf_counter() - t0, selected=r["selected"],
                      selection=r["selection"],
                      trainings=tuple({"seed": x["seed"], "key": x["key"], "dir": str(x["dir"]),
                                       "cached": x["cached"], "selected": x["selected"],
                                       "best_score": _best_score(x, float("nan"))} for x in runs))
    if len(runs) > 1:
        log.info("a3c: training %d of %d (seed %d) has the best snapshot", best + 1, len(runs),
                 r["seed"])
    return out


def _best_score(training: dict, default: float) -> float:
    return max((s["score"] for s in training["selection"]), default=default)


def _loader(config: AgentConfig):
    """``load(path) -> ActorCritic`` of this agent's shape."""
    from afrlift.control.a3c import load_for_env
    return functools.partial(load_for_env, env=config.env, hidden=config.a3c.hidden)


def _train(inputs: AgentInputs, config: AgentConfig, cache: Cache, factory) -> dict:
    """One training (cached by its key) and, with ``snapshot_every``, its best snapshot."""
    from afrlift.control.a3c import A3CTrainer
    t0 = time.perf_counter()
    key = agent_key(inputs, config, cache)
    run_dir = cache.dir("a3c", key)
    summary_path = run_dir / "summary.json"
    a3c = config.a3c
    budget = [a3c.episodes_per_process] * a3c.processes
    summary = read_or_missing(summary_path, read_json, "A3C summary")
    model_ok = read_or_missing(run_dir / "model.pt", _loader(config), "A3C model") is not None
    cached = summary is not None and summary.get("episodes_done") == budget and model_ok
    if not cached:
        cfg = dataclasses.replace(a3c, run_name=a3c.run_name or f"{inputs.experiment}-{key}")
        log.info("a3c %s: %d processes x %d episodes", key, cfg.processes, cfg.episodes_per_process)
        A3CTrainer(cfg, factory, run_dir, n_obs=config.env.n_obs, n_actions=config.env.n_actions,
                   progress=inputs.progress).train(resume=True)
    summary = read_json(summary_path)
    selected, selection = _select(inputs, config, factory, run_dir) if a3c.snapshot_every else ("", ())
    log.info("a3c %s: %s episodes, %s env steps, %s distinct states (%s, %.1f s)", key,
             summary.get("episodes"), summary.get("env_steps"), summary.get("distinct_states"),
             "cached" if cached else "trained", time.perf_counter() - t0)
    return {"seed": a3c.seed, "key": key, "dir": run_dir, "cached": cached, "summary": summary,
            "selected": selected, "selection": selection}


def _select(inputs: AgentInputs, config: AgentConfig, factory, run_dir: pathlib.Path):
    """The best snapshot on the training contexts (afrlift.control.selection), kept in
    ``selection.json`` beside them (paths relative to ``run_dir``, so the cache can move) so a
    cached agent is not scored again; returns its absolute path and every snapshot's score."""
    from afrlift._atomic import atomic_path
    from afrlift.control.selection import GreedyValidation2D, select_snapshot, snapshot_paths
    done = read_or_missing(run_dir / "selection.json", read_json, "A3C snapshot selection")
    if done is None:
        t0 = time.perf_counter()
        score = GreedyValidation2D(factory(), inputs.validation_contexts, config.env.grid(),
                                   config.env.infeed_grid(), inputs.success_ratio)
        best, scores = select_snapshot(
            bar(snapshot_paths(run_dir), inputs.progress, desc="select snapshot", unit="snapshot",
                leave=False), _loader(config), score)
        rel = lambda q: pathlib.Path(q).relative_to(run_dir).as_posix()  # noqa: E731
        done = {"selected": rel(best), "scores": [{**x, "path": rel(x["path"])} for x in scores]}
        with atomic_path(run_dir / "selection.json") as tmp:
            tmp.write_text(json.dumps(done, indent=1))
        log.info("a3c: snapshot of episode %d selected of %d (validation score %.3f; final %.3f; "
                 "%.1f s)", next(x["episode"] for x in done["scores"] if x["path"] == done["selected"]),
                 len(scores), max(x["score"] for x in scores), scores[-1]["score"],
                 time.perf_counter() - t0)
    return str(run_dir / done["selected"]), tuple(done["scores"])


def needs(plan: Plan) -> tuple[str, ...]:
    return ("segmenter",) if plan.vision.mask_source == "segmenter" else ()


def inputs_for(plan: Plan, done: dict) -> tuple[AgentInputs, AgentConfig]:
    return (AgentInputs(measure(plan), reward_masks(plan, done.get("segmenter")), plan.contexts,
                        tuple(train_states(plan)), plan.experiment, plan.progress,
                        plan.training_contexts, plan.reward.success_ratio),
            AgentConfig(plan.a3c, plan.env))
