"""Stage ``evaluate``: the greedy agent on Table 4 and the random scenarios, the brute-force
sweep and the golden-section search beside it, and the reward agreement of segmenter and
ground-truth masks.

Nothing is trained here, so nothing is cached beyond the records and masks it reads.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from afrlift.control import EnvConfig
from afrlift.control.evaluate import Scenario
from afrlift.elevator import RunRecord, StoreMeasure
from afrlift.pipeline.agent import AgentResult
from afrlift.pipeline.cache import Cache
from afrlift.pipeline.configs import EvaluationConfig
from afrlift.pipeline.plan import Plan, baseline_grid, measure, reward_masks, train_states, truth_masks
from afrlift.pipeline.progress import bar
from afrlift.pipeline.results import StageResult
from afrlift.reward import RewardConfig
from afrlift.vision.record_frames import RecordMasks

NAME = "evaluate"
log = logging.getLogger("afrlift.pipeline")


@dataclass(frozen=True)
class EvaluationInputs:
    agent: AgentResult
    measure: StoreMeasure
    masks: RecordMasks
    contexts: Any
    scenarios: tuple[Scenario, ...]
    grids: tuple[tuple[float, ...], ...]
    """The baseline sweep's speeds, one grid per scenario."""
    agreement_records: tuple[RunRecord, ...] = ()
    """Records scored with both mask sources (empty: no agreement table)."""
    truth_masks: Optional[RecordMasks] = None
    progress: bool = False


@dataclass(frozen=True)
class EvaluationSettings:
    evaluation: EvaluationConfig
    env: EnvConfig
    reward: RewardConfig
    hidden: int
    """Hidden width of the agent's network (to load its checkpoint)."""


@dataclass(frozen=True)
class EvaluationResult(StageResult):
    rows: list
    """One row per scenario: the agent beside the baselines (control.evaluate.comparison_rows)."""
    table4: list
    """Table 4 rows of the Table 4 scenarios played."""
    metrics: dict
    agreement: Optional[dict]
    distinct_states: int
    wall_s: float
    traces: list
    """EpisodeTrace.to_dict() of every scenario."""
    sweeps: list
    searches: list


def _metrics(rows: list, sweeps: list, searches: list) -> dict:
    n = len(rows)

    def mean(key: str) -> float:
        return float(np.mean([r[key] for r in rows])) if n else float("nan")
    return {"success_rate": mean("agent_success"), "within_one_step": mean("within_one_step"),
            "within_smallest_step": mean("within_smallest_step"),
            "within_one_step_of_lowest_success": mean("within_one_step_of_lowest_success"),
            "mean_outlet_share": mean("agent_outlet_share"),
            "sweep_success_rate": float(np.mean([bool(np.any(s.success)) for s in sweeps])) if n else float("nan"),
            "search_success_rate": float(np.mean([s.success for s in searches])) if n else float("nan"),
            "scenarios": n}


def _agreement(inputs: EvaluationInputs, reward: RewardConfig) -> Optional[dict]:
    from afrlift.reward import reward_agreement
    if inputs.truth_masks is None:
        return None
    recs = list(inputs.agreement_records)
    if not recs:
        return {}
    d = reward_agreement(recs, inputs.masks, inputs.truth_masks, reward).to_dict()
    d["speeds"] = [r.speed for r in recs]
    return d


def run(inputs: EvaluationInputs, config: EvaluationSettings, cache: Cache) -> EvaluationResult:
    if config.env.two_action:   # belt speed x infeed rate: the 2-D baselines beside the agent
        from afrlift.pipeline.evaluation_2d import run_2d
        return run_2d(inputs, config)
    from afrlift.control import EnvFactory
    from afrlift.control.a3c import load_for_env
    from afrlift.control.baselines import brute_force_sweep, golden_section_search
    from afrlift.control.evaluate import comparison_rows, run_greedy
    from afrlift.control.plots import table4_rows
    t0 = time.perf_counter()
    model = load_for_env(inputs.agent.model_path, config.env, hidden=config.hidden)
    model.eval()
    env = EnvFactory(inputs.measure, inputs.masks, inputs.contexts, config.env)()
    traces = [run_greedy(model, env, s) for s in bar(inputs.scenarios, inputs.progress,
                                                     desc="evaluate agent", unit="scenario")]
    ev = env.unwrapped.evaluator
    sweeps, searches = [], []
    for tr, grid in bar(list(zip(traces, inputs.grids)), inputs.progress, desc="baselines", unit="scenario"):
        sweeps.append(brute_force_sweep(ev, tr.scenario.context, np.asarray(grid)))
        searches.append(golden_section_search(ev, tr.scenario.context, np.asarray(grid)))
    steps = [abs(a) for a in config.env.actions if a != 0]
    rows = comparison_rows(traces, sweeps, searches, agent_step=max(steps), smallest_step=min(steps))
    t4 = [t for t in traces if t.scenario.name.startswith("table4")]
    out = EvaluationResult(rows=rows, table4=table4_rows(t4) if t4 else [],
                           metrics=_metrics(rows, sweeps, searches),
                           agreement=_agreement(inputs, config.reward), distinct_states=len(ev.distinct),
                           wall_s=time.perf_counter() - t0, traces=[t.to_dict() for t in traces],
                           sweeps=[s.to_dict() for s in sweeps], searches=[s.to_dict() for s in searches])
    m = out.metrics
    log.info("evaluate: success %.2f, within one step %.2f over %d scenarios (%.1f s)",
             m["success_rate"], m["within_one_step"], m["scenarios"], out.wall_s)
    return out


def needs(plan: Plan) -> tuple[str, ...]:
    """The agent, its masks' segmenter and the DQN baseline (shown beside it) where enabled."""
    seg = ("segmenter",) if plan.vision.mask_source == "segmenter" else ()
    return seg + ("a3c",) + (("dqn",) if plan.evaluation.dqn_steps > 0 else ())


def _agreement_records(plan: Plan) -> tuple[RunRecord, ...]:
    m = measure(plan)
    states = [s for s in train_states(plan) if m.cached(*s)]
    k = plan.evaluation.agreement_records
    if len(states) > k:
        states = [states[int(round(i))] for i in np.linspace(0, len(states) - 1, k)]
    return tuple(m(c, v) for c, v in states)


def inputs_for(plan: Plan, done: dict) -> tuple[EvaluationInputs, EvaluationSettings]:
    agree = plan.vision.mask_source == "segmenter"
    inputs = EvaluationInputs(
        agent=done["a3c"], measure=measure(plan), masks=reward_masks(plan, done.get("segmenter")),
        contexts=plan.contexts, scenarios=plan.scenarios,
        grids=tuple(tuple(float(v) for v in baseline_grid(plan, s.context)) for s in plan.scenarios),
        agreement_records=_agreement_records(plan) if agree else (),
        truth_masks=truth_masks(plan) if agree else None, progress=plan.progress)
    return inputs, EvaluationSettings(plan.evaluation, plan.env, plan.reward, plan.a3c.hidden)
