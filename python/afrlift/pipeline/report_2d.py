"""The two-action evaluation (belt speed x infeed rate) in the run directory and the report:
its files and figures (:func:`publish_2d`, called by :mod:`afrlift.pipeline.publish`) and its
report section (:func:`evaluation_section_2d`, called by :mod:`afrlift.pipeline.report`).

Per material, the front figure of its Table 4 case (its first scenario without Table 4):
the outlet share against the delivered mass flow over the 2-D sweep's grid, the feasibility
line, the sweep's best feasible point and the agent's end point, beside the agent's path over
the (speed, infeed) plane.
"""
from __future__ import annotations

import html
import pathlib

import numpy as np

from afrlift.pipeline.results import write_json

COLUMNS = ("scenario", "material", "psd", "start_speed", "start_infeed_rate", "final_speed",
           "final_infeed_rate", "agent_success", "agent_failure", "agent_cycle_states",
           "agent_outlet_share", "agent_mass_flow", "agent_simulations", "sweep_best_speed",
           "sweep_best_infeed_rate", "sweep_best_mass_flow", "sweep_simulations",
           "agent_mass_flow_ratio", "agent_meets_goal", "search_speed", "search_infeed_rate",
           "search_mass_flow", "search_share", "search_simulations")
"""Columns of the report's table (comparison.csv has every column of the rows)."""

_ARRAYS = ("speeds", "infeed_rates", "outlet_share", "mass_flow", "success")


def sweep_from_dict(d: dict):
    """A :class:`~afrlift.control.baselines_2d.Sweep2DResult` back from its ``to_dict``."""
    from afrlift.control.baselines_2d import Sweep2DResult
    return Sweep2DResult(**{k: np.asarray(v) if k in _ARRAYS else v for k, v in d.items()})


def _front_cases(traces: list) -> list[int]:
    """Per material (in scenario order), the index of its Table 4 trace, else its first."""
    out = []
    for mat in dict.fromkeys(t.scenario.context.material for t in traces):
        idx = [i for i, t in enumerate(traces) if t.scenario.context.material == mat]
        t4 = [i for i in idx if traces[i].scenario.name.startswith("table4")]
        out.append((t4 or idx)[0])
    return out


def publish_2d(res, plan, out: pathlib.Path) -> list[str]:
    """Traces, 2-D sweeps and searches as JSON, comparison.csv/html, the front figures."""
    from afrlift.control import plots
    from afrlift.control.evaluate import EpisodeTrace
    from afrlift.control.plots_2d import fig_front
    ev_dir = out / "evaluation"
    ev_dir.mkdir(exist_ok=True)
    write_json(ev_dir / "traces.json", res.traces)
    write_json(ev_dir / "sweeps_2d.json", res.sweeps)
    write_json(ev_dir / "searches_2d.json", res.searches)
    plots.write_table(res.rows, ev_dir / "comparison.csv", ev_dir / "comparison.html",
                      caption="Agent vs 2-D brute-force sweep and 2-D pattern search "
                              "(mass flows in kg/s into the chute)")
    traces = [EpisodeTrace.from_dict(d) for d in res.traces]
    names = []
    for k in _front_cases(traces):
        tr, sc = traces[k], traces[k].scenario
        name = f"front_{sc.context.material}.png"
        fig_front(sweep_from_dict(res.sweeps[k]), tr, out / "figures" / name,
                  success_ratio=plan.reward.success_ratio,
                  title=f"{sc.name}: {sc.context.material} "
                        + "/".join(f"{100 * q:.0f}" for q in sc.context.psd) + " %")
        names.append(name)
    return names


def evaluation_section_2d(plan, ev, table) -> str:
    """The report's evaluation section of a two-action run; ``table(header, rows, caption)``
    is the report's table writer."""
    m = ev.metrics
    parts = ["<h2>Evaluation: belt speed and infeed rate</h2>",
             table(list(COLUMNS), [[r.get(k, "") for k in COLUMNS] for r in ev.rows],
                   "Agent beside the 2-D brute-force sweep and the 2-D pattern search (mass "
                   "flows in kg/s into the chute, full bucket width)"),
             f"<p class='note'>On {m['random_goal']} of {m['random_scenarios']} random scenarios "
             f"the agent ends with an outlet share >= {plan.reward.success_ratio} and a delivered "
             f"mass flow within 10 % of the 2-D sweep's best feasible one, with fewer simulations "
             f"than the sweep ({m['goal']} of {m['scenarios']} with Table 4). Over all "
             f"scenarios: success {m['success_rate']:.2f}, mean outlet share "
             f"{m['mean_outlet_share']:.3f}, mean agent / sweep mass flow "
             f"{m['mean_mass_flow_ratio']:.3f}; simulations per scenario: agent "
             f"{m['agent_simulations_mean']:.1f}, pattern search "
             f"{m['search_simulations_mean']:.1f}, sweep {m['sweep_simulations_mean']:.0f}; the "
             f"pattern search ends within 10 % of the sweep's best in "
             f"{m['search_within_tolerance']:.2f} of them.</p>"]
    cycles = [r for r in ev.rows if r.get("agent_cycle")]
    if cycles:   # a greedy policy that revisits a state it does not hold loops until truncation
        parts.append("<p class='note'><b>Cycles (failures):</b> " + "; ".join(
            f"{html.escape(str(r['scenario']))} ({r['material']} {r['psd']}): "
            f"{html.escape(str(r['agent_cycle_states']))} (speed/infeed, m/s)" for r in cycles) + ".</p>")
    return "\n".join(parts)
