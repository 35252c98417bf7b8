"""The report's evaluation section for the two-action experiments (belt speed x infeed rate)."""
from __future__ import annotations

import html

COLUMNS = ["scenario", "material", "psd", "start_speed", "start_infeed_rate", "final_speed",
           "final_infeed_rate", "agent_success", "agent_failure", "agent_cycle_states",
           "agent_outlet_share", "agent_mass_flow", "agent_simulations", "sweep_best_speed",
           "sweep_best_infeed_rate", "sweep_best_mass_flow", "sweep_simulations",
           "agent_mass_flow_ratio", "agent_within_tolerance", "search_speed", "search_infeed_rate",
           "search_mass_flow", "search_share", "search_simulations"]


def evaluation_parts(ev: dict, table, figure, figs) -> list[str]:
    """HTML parts: the comparison table, the headline, the cycles and the front figures."""
    m = ev["metrics"]
    parts = ["<h2>Evaluation: belt speed and infeed rate</h2>",
             table(COLUMNS, [[r.get(k, "") for k in COLUMNS] for r in ev["rows"]],
                   "Agent beside the 2-D brute-force sweep and the 2-D pattern search "
                   "(mass flows in kg/s into the chute, full bucket width)"),
             f"<p class='note'>On {m['random_goal']} of {m['random_scenarios']} random scenarios the "
             f"agent ends with an outlet share >= 0.95 and a delivered mass flow within 10 % of the "
             f"2-D sweep's best feasible one, with fewer simulations than the sweep. Over all "
             f"{m['scenarios']} scenarios: success {m['success_rate']:.2f}, mean outlet share "
             f"{m['mean_outlet_share']:.3f}, mean agent / sweep mass flow "
             f"{m['mean_mass_flow_ratio']:.3f}; simulations per scenario: agent "
             f"{m['agent_simulations_mean']:.1f}, pattern search {m['search_simulations_mean']:.1f}, "
             f"sweep {m['sweep_simulations_mean']:.0f}; the pattern search is within 10 % of the "
             f"sweep's best in {m['search_within_tolerance']:.2f} of them.</p>"]
    cyc = [r for r in ev["rows"] if r.get("agent_cycle")]
    if cyc:
        parts.append("<p class='note'><b>Cycles (failures):</b> " + "; ".join(
            f"{html.escape(r['scenario'])} ({r['material']} {r['psd']}): "
            f"{html.escape(r['agent_cycle_states'])} (speed/infeed, m/s)" for r in cyc) + ".</p>")
    parts += [figure(f) for f in ev["figures"] if (figs / f).exists()]
    return parts
