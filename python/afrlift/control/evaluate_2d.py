"""Greedy evaluation in the env's two-action mode (belt speed and infeed rate) and its
comparison with the 2-D baselines (:mod:`afrlift.control.baselines_2d`).

An episode of the two-action mode does not end at the first success: the agent is paid every
step and settles on an operating point by holding it. Greedy play is deterministic, so it stops
at the first state it revisits (:mod:`afrlift.control.cycles`):

* a period-1 revisit of a feasible state (m_o >= 0.95 m_i) is the agent's operating point:
  a success;
* any other revisit is a cycle (the policy loops between states or holds an infeasible one):
  a failure, named in the trace;
* without a revisit the episode is truncated after ``max_steps``; it succeeds when its last
  state is feasible.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from afrlift.control.baselines_2d import Search2DResult, Sweep2DResult
from afrlift.control.cycles import first_revisit
from afrlift.control.evaluate import EpisodeTrace, Scenario, play_greedy


def _settled(trace: EpisodeTrace, states: list, successes: list, terminated: bool,
             truncated: bool) -> bool:
    """The two-action episode's end: the first revisit (a feasible hold = success, else a
    cycle), else the end of the episode (success when its last state is feasible)."""
    rev = first_revisit(states)
    if rev is not None:
        trace.success = rev.period == 1 and successes[rev.start]
        if not trace.success:
            trace.cycle, trace.cycle_start = list(rev.states), rev.start
        return True
    if terminated or truncated:
        trace.success = bool(successes[-1])
        return True
    return False


def run_greedy_2d(model, env, scenario: Scenario, start_infeed_rate: float | None = None) -> EpisodeTrace:
    """Play ``scenario`` greedily in a two-action env (start infeed: the scenario context's,
    or ``start_infeed_rate``) until it settles, cycles or is truncated."""
    if not env.unwrapped.config.two_action:
        raise ValueError("run_greedy_2d needs an env in the two-action mode "
                         "(EnvConfig.infeed_actions non-empty); use run_greedy otherwise")
    opts = {} if start_infeed_rate is None else {"infeed_rate": start_infeed_rate}
    return play_greedy(model, env, scenario, _settled, options=opts)


def comparison_rows_2d(traces: Sequence[EpisodeTrace], sweeps: Sequence[Sweep2DResult],
                       searches: Sequence[Search2DResult] = (), tolerance: float = 0.10) -> list[dict]:
    """One row per scenario: the agent's end point (speed, infeed, outlet share, delivered mass
    flow [kg/s], distinct states) beside the 2-D sweep's best feasible point and the pattern
    search. ``agent_within_tolerance``: the agent ends feasible with a mass flow >= (1 -
    ``tolerance``) of the sweep's best feasible one; ``agent_fewer_simulations``: it needed
    fewer distinct states than the sweep."""
    if len(sweeps) != len(traces) or (searches and len(searches) != len(traces)):
        raise ValueError(f"need one sweep (and search) per trace: {len(traces)} traces, "
                         f"{len(sweeps)} sweeps, {len(searches)} searches")
    if not 0.0 <= tolerance < 1.0:
        raise ValueError(f"tolerance = {tolerance!r} is outside the allowed range [0, 1)")
    rows = []
    for k, (tr, sw) in enumerate(zip(traces, sweeps)):
        sims = len({(round(v, 6), round(r, 6)) for v, r in zip(tr.speeds, tr.infeed_rates)})
        flow, share = float(tr.mass_flow[-1]), float(tr.outlet_share[-1])
        ok = bool(tr.success and np.isfinite(sw.best_mass_flow)
                  and flow >= (1.0 - tolerance) * sw.best_mass_flow)
        row = {"scenario": tr.scenario.name, "material": tr.scenario.context.material,
               "psd": "/".join(f"{100 * p:.0f}" for p in tr.scenario.context.psd),
               "start_speed": tr.scenario.start_speed, "start_infeed_rate": tr.infeed_rates[0],
               "final_speed": tr.final_speed, "final_infeed_rate": tr.infeed_rates[-1],
               "agent_success": tr.success, "agent_steps": tr.steps,
               "agent_cycle": tr.cycled, "agent_cycle_states": tr.cycle_text,
               "agent_failure": tr.failure,
               "agent_outlet_share": share, "agent_mass_flow": flow, "agent_simulations": sims,
               "sweep_best_speed": sw.best_speed, "sweep_best_infeed_rate": sw.best_infeed_rate,
               "sweep_best_mass_flow": sw.best_mass_flow, "sweep_best_share": sw.best_share,
               "sweep_simulations": sw.n_simulations,
               "agent_mass_flow_ratio": flow / sw.best_mass_flow if np.isfinite(sw.best_mass_flow)
               and sw.best_mass_flow > 0 else float("nan"),
               "agent_within_tolerance": ok,
               "agent_fewer_simulations": sims < sw.n_simulations}
        if searches:
            se = searches[k]
            row.update(search_speed=se.best_speed, search_infeed_rate=se.best_infeed_rate,
                       search_mass_flow=se.best_mass_flow, search_share=se.best_share,
                       search_success=se.success, search_simulations=se.n_simulations)
        rows.append(row)
    return rows
