"""The two-action experiments (belt speed and infeed rate, ``rl.env.infeed_actions`` set):
the states the fill needs over speed x infeed, and the evaluation against the 2-D baselines.

Called from :mod:`orchestrator.stages` where ``plan.env.two_action`` is true; the single-action
experiments never reach this module.
"""
from __future__ import annotations

import dataclasses
import pathlib
import time

import numpy as np

from afrlift.control.context import ElevatorContext
from orchestrator.stages import RunContext, _json, _tqdm, log


def _at(ctx: ElevatorContext, rate: float) -> ElevatorContext:
    return dataclasses.replace(ctx, infeed_rate=float(rate))


def train_states(rc: RunContext) -> list[tuple[ElevatorContext, float]]:
    """Every (infeed, speed) of the env's grids for each discrete training context."""
    env = rc.plan.env
    return [(_at(c, r), float(v)) for c in rc.plan.training_contexts
            for r in env.infeed_grid() for v in env.grid()]


def sweep_states(rc: RunContext, context: ElevatorContext) -> list[tuple[ElevatorContext, float]]:
    """The 2-D sweep's grid of one scenario: the baseline speeds x the env's infeed rates."""
    return [(_at(context, r), float(v)) for r in rc.plan.env.infeed_grid()
            for v in rc.baseline_grid(context)]


def stage_evaluate(rc: RunContext) -> dict:
    """Greedy agent (two-action mode) on Table 4 and the random scenarios beside the 2-D sweep
    and the 2-D pattern search (both on the sweep's grid); per material the front figure (outlet share against delivered
    mass flow over the sweep grid) with the agent's end point."""
    from afrlift.control import plots
    from afrlift.control.a3c import load_model
    from afrlift.control.baselines_2d import brute_force_sweep_2d, pattern_search_2d
    from afrlift.control.evaluate_2d import comparison_rows_2d, run_greedy_2d
    from afrlift.control.plots_2d import fig_front
    p = rc.plan
    t0 = time.perf_counter()
    a3c = rc.a3c()
    model = load_model(pathlib.Path(a3c["dir"]) / "model.pt", hidden=p.a3c.hidden,
                       n_actions=p.env.n_actions)
    model.eval()
    env = rc.env_factory()()
    traces = [run_greedy_2d(model, env, s) for s in _tqdm(p.scenarios, p, desc="evaluate agent",
                                                          unit="scenario")]
    ev = env.unwrapped.evaluator
    rates = p.env.infeed_grid()
    sweeps, searches = [], []
    for tr in _tqdm(traces, p, desc="2-D baselines", unit="scenario"):
        ctx = tr.scenario.context
        sweeps.append(brute_force_sweep_2d(ev, ctx, rc.baseline_grid(ctx), rates))
        # on the sweep's grid: its records are in the store after the fill, so the search's
        # cost is its count of distinct states, not new simulations
        searches.append(pattern_search_2d(ev, ctx, rc.baseline_grid(ctx), rates,
                                          start=(tr.scenario.start_speed, ctx.infeed_rate)))
    rows = comparison_rows_2d(traces, sweeps, searches)
    ev_dir = rc.out / "evaluation"
    ev_dir.mkdir(exist_ok=True)
    _json(ev_dir / "traces.json", [t.to_dict() for t in traces])
    _json(ev_dir / "sweeps_2d.json", [s.to_dict() for s in sweeps])
    _json(ev_dir / "searches_2d.json", [s.to_dict() for s in searches])
    plots.write_table(rows, ev_dir / "comparison.csv", ev_dir / "comparison.html",
                      caption="Agent vs 2-D brute-force sweep and 2-D pattern search")
    figures = []
    for mat in dict.fromkeys(t.scenario.context.material for t in traces):
        k = next((i for i, t in enumerate(traces) if t.scenario.context.material == mat
                  and t.scenario.name.startswith("table4")),
                 next(i for i, t in enumerate(traces) if t.scenario.context.material == mat))
        name = f"front_{mat}.png"
        fig_front(sweeps[k], traces[k], rc.figs / name, success_ratio=p.reward.success_ratio,
                  title=f"{traces[k].scenario.name}: {mat} "
                        + "/".join(f"{100 * q:.0f}" for q in traces[k].scenario.context.psd))
        figures.append(name)
    rnd = [r for r in rows if not r["scenario"].startswith("table4")]

    def mean(key: str, rs=rows) -> float:
        vals = [float(r[key]) for r in rs if r[key] == r[key]]
        return float(np.mean(vals)) if vals else float("nan")
    goal = [r["agent_success"] and r["agent_outlet_share"] >= p.reward.success_ratio
            and r["agent_within_tolerance"] and r["agent_fewer_simulations"] for r in rnd]
    metrics = {"success_rate": mean("agent_success"), "scenarios": len(rows),
               "mean_outlet_share": mean("agent_outlet_share"),
               "mean_mass_flow_ratio": mean("agent_mass_flow_ratio"),
               "within_tolerance": mean("agent_within_tolerance"),
               "cycles": int(sum(r["agent_cycle"] for r in rows)),
               "random_goal": int(sum(goal)), "random_scenarios": len(rnd),
               "agent_simulations_mean": mean("agent_simulations"),
               "sweep_simulations_mean": mean("sweep_simulations"),
               "search_simulations_mean": mean("search_simulations"),
               "search_within_tolerance": float(np.mean(
                   [bool(se.success and np.isfinite(sw.best_mass_flow)
                         and se.best_mass_flow >= 0.9 * sw.best_mass_flow)
                    for se, sw in zip(searches, sweeps)])) if rows else float("nan")}
    out = {"two_action": True, "rows": rows, "table4": [], "metrics": metrics, "agreement": None,
           "figures": figures, "distinct_states": len(ev.distinct), "wall_s": time.perf_counter() - t0}
    log.info("evaluate (speed x infeed): success %.2f, %d/%d random scenarios feasible within 10 %% "
             "of the sweep's best with fewer simulations, %d cycles (%.1f s)", metrics["success_rate"],
             metrics["random_goal"], len(rnd), metrics["cycles"], out["wall_s"])
    return out
