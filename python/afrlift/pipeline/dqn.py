"""Stage ``dqn``: the Stable-Baselines3 DQN baseline beside A3C (``evaluation.dqn_steps``).

Trained on the same environment, contexts, outcome store and masks as the A3C agent, for a
budget of environment steps from ``evaluation.dqn_seed``; cached by everything that changes what
it experiences (:func:`afrlift.pipeline.agent.experience`) and its own config, so a rerun
trains nothing. Its greedy policy is then played on the evaluation scenarios exactly as the A3C
agent is (:func:`afrlift.control.evaluate.run_greedy`, in an environment of its own so the two
agents' simulation counts stay apart); the evaluation table and the report show its rows beside
A3C's. Needs the optional extra ``pip install 'afrlift[sb3]'`` (the Hydra app says so at
start-up when the config asks for the baseline and the package is missing).
"""
from __future__ import annotations

import logging
import pathlib
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from afrlift._cache_files import read_json, read_or_missing
from afrlift.control import EnvConfig
from afrlift.control.baselines_sb3 import DQNConfig
from afrlift.control.evaluate import Scenario
from afrlift.elevator import StoreMeasure
from afrlift.pipeline.agent import experience
from afrlift.pipeline.cache import Cache, build_once
from afrlift.pipeline.plan import Plan, measure, reward_masks
from afrlift.pipeline.progress import bar
from afrlift.pipeline.results import StageResult, write_json
from afrlift.vision.record_frames import RecordMasks

NAME = "dqn"
SKIPPED = "evaluation.dqn_steps is 0 (the DQN baseline is off)"
log = logging.getLogger("afrlift.pipeline")

ROW_KEYS = ("scenario", "material", "psd", "start_speed", "final_speed", "success", "steps",
            "failure", "cycle_states", "outlet_share", "simulations")
"""One row per scenario: the DQN's greedy episode (speeds in m/s, outlet share m_o/m_i)."""


@dataclass(frozen=True)
class DQNInputs:
    measure: StoreMeasure
    masks: RecordMasks
    contexts: Any
    """The training-context sampler (A3C's)."""
    scenarios: tuple[Scenario, ...]
    progress: bool = False


@dataclass(frozen=True)
class DQNSettings:
    dqn: DQNConfig
    env: EnvConfig
    tensorboard: bool = False
    """SB3's TensorBoard scalars of the training into ``<dir>/tensorboard`` (not part of the key)."""


@dataclass(frozen=True)
class DQNStageResult(StageResult):
    key: str
    dir: str
    """The training directory (weights.pt: the Q-network's state dict; summary.json)."""
    cached: bool
    summary: dict
    """Training: config, timesteps, episodes, successes, n_simulations (distinct states)."""
    rows: list
    """One row per scenario (ROW_KEYS)."""
    metrics: dict
    """success_rate, mean_outlet_share, scenarios, play_simulations (distinct states played)."""
    traces: list
    """EpisodeTrace.to_dict() of every scenario."""
    wall_s: float


def dqn_key(inputs: DQNInputs, config: DQNSettings, cache: Cache) -> str:
    return cache.key({"dqn": config.dqn.to_dict(),
                      **experience(inputs.measure, inputs.masks, inputs.contexts, config.env), "v": 1})


def _factory(inputs: DQNInputs, config: DQNSettings):
    from afrlift.control import EnvFactory
    return EnvFactory(inputs.measure, inputs.masks, inputs.contexts, config.env)


def _train(inputs: DQNInputs, config: DQNSettings, folder: pathlib.Path) -> None:
    from afrlift.control.baselines_sb3 import train_dqn
    t0, c0 = time.perf_counter(), time.process_time()
    folder.mkdir(parents=True)
    result = train_dqn(_factory(inputs, config), config.dqn,
                       tensorboard_dir=folder / "tensorboard" if config.tensorboard else None)
    result.save_weights(folder / "weights.pt")
    write_json(folder / "summary.json", {**result.summary(), "train_wall_s": time.perf_counter() - t0,
                                         "train_cpu_s": time.process_time() - c0})


def _verify(folder: pathlib.Path) -> dict:
    summary = read_json(folder / "summary.json")
    if not (folder / "weights.pt").is_file():
        raise ValueError(f"{folder}: weights.pt is missing")
    return summary


def _row(trace) -> dict:
    ctx = trace.scenario.context
    return {"scenario": trace.scenario.name, "material": ctx.material,
            "psd": "/".join(f"{100 * p:.0f}" for p in ctx.psd),
            "start_speed": trace.scenario.start_speed, "final_speed": trace.final_speed,
            "success": trace.success, "steps": trace.steps, "failure": trace.failure,
            "cycle_states": trace.cycle_text, "outlet_share": trace.outlet_share[-1],
            "simulations": len(set(np.round(trace.speeds, 6)))}


def run(inputs: DQNInputs, config: DQNSettings, cache: Cache) -> DQNStageResult:
    from afrlift.control.baselines_sb3 import load_dqn_policy
    from afrlift.control.evaluate import run_greedy
    t0 = time.perf_counter()
    key = dqn_key(inputs, config, cache)
    folder = cache.dir("dqn", key)
    cached = read_or_missing(folder, _verify, "DQN baseline") is not None
    if not cached:
        log.info("dqn %s: %d steps, seed %d", key, config.dqn.total_timesteps, config.dqn.seed)
    build_once(folder, lambda tmp: _train(inputs, config, tmp), _verify, "DQN baseline")
    summary = _verify(folder)
    env = _factory(inputs, config)()
    policy = load_dqn_policy(folder / "weights.pt", env, config.dqn).eval()
    traces = [run_greedy(policy, env, s) for s in bar(inputs.scenarios, inputs.progress,
                                                      desc="evaluate DQN", unit="scenario")]
    rows = [_row(t) for t in traces]
    metrics = {"success_rate": float(np.mean([r["success"] for r in rows])) if rows else float("nan"),
               "mean_outlet_share": float(np.mean([r["outlet_share"] for r in rows])) if rows else float("nan"),
               "scenarios": len(rows), "play_simulations": len(env.unwrapped.evaluator.distinct)}
    out = DQNStageResult(key=key, dir=str(folder), cached=cached, summary=summary, rows=rows,
                         metrics=metrics, traces=[t.to_dict() for t in traces],
                         wall_s=time.perf_counter() - t0)
    log.info("dqn %s: %s steps, %s distinct states in training (%s); success %.2f over %d "
             "scenarios (%.1f s)", key, summary.get("timesteps"), summary.get("n_simulations"),
             "cached" if cached else "trained", metrics["success_rate"], len(rows), out.wall_s)
    return out


def with_dqn(rows: list, dqn) -> list:
    """The evaluation's rows with the DQN's greedy episode of the same scenario beside (``dqn_*``)."""
    if dqn is None:
        return rows
    by = {r["scenario"]: r for r in dqn.rows}
    keys = ("final_speed", "outlet_share", "success", "steps", "failure", "cycle_states", "simulations")
    return [{**r, **{f"dqn_{k}": by[r["scenario"]][k] for k in keys if r["scenario"] in by}} for r in rows]


def enabled(plan: Plan) -> bool:
    return plan.evaluation.dqn_steps > 0


def needs(plan: Plan) -> tuple[str, ...]:
    return ("segmenter",) if plan.vision.mask_source == "segmenter" else ()


def inputs_for(plan: Plan, done: dict) -> tuple[DQNInputs, DQNSettings]:
    ev = plan.evaluation
    dqn = DQNConfig(total_timesteps=ev.dqn_steps, seed=ev.dqn_seed, hidden=plan.a3c.hidden,
                    learning_rate=plan.a3c.lr, gamma=plan.a3c.gamma)
    return (DQNInputs(measure(plan), reward_masks(plan, done.get("segmenter")), plan.contexts,
                      plan.scenarios, plan.progress),
            DQNSettings(dqn, plan.env, ev.dqn_tensorboard))
