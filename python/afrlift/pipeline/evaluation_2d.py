"""Stage ``evaluate`` in the two-action mode (``rl.env.infeed_actions`` set): the greedy agent
changing belt speed and infeed rate on Table 4 and the random scenarios, beside the 2-D
brute-force sweep and the 2-D pattern search over the scenario's speed grid x the env's infeed
grid (:mod:`afrlift.control.baselines_2d`).

:func:`afrlift.pipeline.evaluation.run` hands over here; the inputs, settings and result are
that stage's. A scenario meets the goal (:func:`meets_goal`) when the agent ends feasible with
an outlet share >= ``reward.success_ratio``, delivering at least ``1 - TOLERANCE`` of the
sweep's best feasible mass flow, with fewer simulations (distinct states) than the sweep.
"""
from __future__ import annotations

import logging
import time

import numpy as np

from afrlift.pipeline.evaluation import (EvaluationInputs, EvaluationResult, EvaluationSettings,
                                         _agreement)
from afrlift.pipeline.progress import bar

log = logging.getLogger("afrlift.pipeline")

TOLERANCE = 0.10
"""The agent's delivered mass flow must be within this fraction of the sweep's best feasible one."""


def meets_goal(row: dict, success_ratio: float) -> bool:
    """The figure's rule on one comparison row (control.evaluate_2d.comparison_rows_2d)."""
    return bool(row["agent_success"] and row["agent_outlet_share"] >= success_ratio
                and row["agent_within_tolerance"] and row["agent_fewer_simulations"])


def _mean(rows: list, key: str) -> float:
    vals = [float(r[key]) for r in rows if r.get(key) is not None and float(r[key]) == float(r[key])]
    return float(np.mean(vals)) if vals else float("nan")


def metrics_2d(rows: list, sweeps: list, searches: list) -> dict:
    """Success, the goal over the random scenarios, mass flows and simulations per scenario."""
    rnd = [r for r in rows if r["scenario"].startswith("random")]
    flows = [(se.best_mass_flow, sw.best_mass_flow) for se, sw in zip(searches, sweeps)]
    return {"success_rate": _mean(rows, "agent_success"), "scenarios": len(rows),
            "mean_outlet_share": _mean(rows, "agent_outlet_share"),
            "mean_mass_flow_ratio": _mean(rows, "agent_mass_flow_ratio"),
            "within_tolerance": _mean(rows, "agent_within_tolerance"),
            "goal": int(sum(r["agent_meets_goal"] for r in rows)),
            "random_goal": int(sum(r["agent_meets_goal"] for r in rnd)),
            "random_scenarios": len(rnd),
            "cycles": int(sum(bool(r["agent_cycle"]) for r in rows)),
            "agent_simulations_mean": _mean(rows, "agent_simulations"),
            "sweep_simulations_mean": _mean(rows, "sweep_simulations"),
            "search_simulations_mean": _mean(rows, "search_simulations"),
            "sweep_success_rate": float(np.mean([bool(np.any(s.success)) for s in sweeps]))
            if sweeps else float("nan"),
            "search_success_rate": _mean(rows, "search_success"),
            "search_within_tolerance": float(np.mean(
                [bool(se.success and np.isfinite(b) and f >= (1 - TOLERANCE) * b)
                 for (f, b), se in zip(flows, searches)])) if searches else float("nan")}


def run_2d(inputs: EvaluationInputs, config: EvaluationSettings) -> EvaluationResult:
    """The agent and the 2-D baselines on every scenario (see the module docstring)."""
    from afrlift.control import EnvFactory
    from afrlift.control.a3c import load_for_env
    from afrlift.control.baselines_2d import brute_force_sweep_2d, pattern_search_2d
    from afrlift.control.evaluate_2d import comparison_rows_2d, run_greedy_2d
    t0 = time.perf_counter()
    model = load_for_env(inputs.agent.model_path, config.env, hidden=config.hidden)
    model.eval()
    env = EnvFactory(inputs.measure, inputs.masks, inputs.contexts, config.env)()
    traces = [run_greedy_2d(model, env, s) for s in bar(inputs.scenarios, inputs.progress,
                                                        desc="evaluate agent", unit="scenario")]
    ev = env.unwrapped.evaluator
    rates = config.env.infeed_grid()
    sweeps, searches = [], []
    for tr, grid in bar(list(zip(traces, inputs.grids)), inputs.progress, desc="2-D baselines",
                        unit="scenario"):
        ctx = tr.scenario.context
        sweeps.append(brute_force_sweep_2d(ev, ctx, grid, rates))
        # from the agent's start: both begin where the operator left the elevator
        searches.append(pattern_search_2d(ev, ctx, grid, rates, start=(tr.speeds[0], tr.infeed_rates[0])))
    rows = comparison_rows_2d(traces, sweeps, searches, tolerance=TOLERANCE)
    for r in rows:
        r["agent_meets_goal"] = meets_goal(r, config.reward.success_ratio)
    out = EvaluationResult(rows=rows, table4=[], metrics=metrics_2d(rows, sweeps, searches),
                           agreement=_agreement(inputs, config.reward), distinct_states=len(ev.distinct),
                           wall_s=time.perf_counter() - t0, traces=[t.to_dict() for t in traces],
                           sweeps=[s.to_dict() for s in sweeps], searches=[s.to_dict() for s in searches])
    m = out.metrics
    log.info("evaluate (speed x infeed): %d/%d random scenarios feasible within %.0f %% of the "
             "sweep's best mass flow with fewer simulations; success %.2f, %d cycles (%.1f s)",
             m["random_goal"], m["random_scenarios"], 100 * TOLERANCE, m["success_rate"],
             m["cycles"], out.wall_s)
    return out
