"""The top of the report: what was run, the recommended belt speed of each scenario and whether
each agent reached it, and a warning for every figure that says not to trust a part.

The recommended speed of a scenario is the brute-force sweep's optimum (its highest outlet share
m_o/m_i over the speed grid); an agent reached it when its greedy episode ended in success
within one action (the largest speed change of the action set) of it. Warnings are functions
``(plan, results) -> list[str]`` in :data:`WARNINGS`; a stage with its own failure modes adds one.
"""
from __future__ import annotations

import html

from afrlift.pipeline.plan import Plan
from afrlift.pipeline.report_html import Col, percent, speed, table

SHIFTED_DICE_MIN = 0.5
"""Below this dice on the shifted set (unseen sprites, paint, light, blur) the segmenter is not
to be used on real frames."""
TEST_DICE_MIN = 0.8
"""Below this dice on the synthetic test set the segmenter's masks (and the rewards from them)
are not to be trusted."""
REWARD_DIFF_MAX = 0.25
"""Mean |reward(segmenter masks) - reward(ground-truth masks)| per record above which the
reward the agent learnt from is flagged."""
TRAIN_SUCCESS_MIN = 0.5
"""Success share of the last 20 % of A3C's training episodes below which training is flagged
as not converged."""


def largest_action(plan: Plan) -> float:
    return max(abs(a) for a in plan.env.actions if a != 0)


def _verdict(success: bool, end: float, target: float, failure: str, cycle: str, tol: float) -> str:
    if success and abs(end - target) <= tol + 1e-9:
        return "yes"
    if success:
        return f"no: succeeded at {end:.2f} m/s, {abs(end - target):.2f} m/s from it"
    return f"no: {failure}" + (f" ({cycle} m/s)" if cycle else "")


def summary_rows(plan: Plan, results: dict) -> list[dict]:
    """One row per evaluated scenario: recommended speed and share, each agent's end and verdict."""
    ev = results.get("evaluate")
    if ev is None:
        return []
    tol = largest_action(plan)
    dqn = {r["scenario"]: r for r in results["dqn"].rows} if "dqn" in results else {}
    rows = []
    for r in ev.rows:
        if "sweep_optimum_speed" not in r:      # not a belt-speed scenario: its own section's
            continue
        row = {"scenario": r["scenario"], "material": r["material"], "psd": r["psd"],
               "speed": r["sweep_optimum_speed"], "share": r["sweep_optimum_share"],
               "a3c_end": r["final_speed"], "a3c_success": bool(r["agent_success"]), "a3c_share": r["agent_outlet_share"],
               "a3c": _verdict(r["agent_success"], r["final_speed"], r["sweep_optimum_speed"],
                               r.get("agent_failure", ""), r.get("agent_cycle_states", ""), tol)}
        d = dqn.get(r["scenario"])
        if d is not None:
            row.update(dqn_end=d["final_speed"], dqn_share=d["outlet_share"],
                       dqn_success=bool(d["success"]),
                       dqn=_verdict(d["success"], d["final_speed"], r["sweep_optimum_speed"],
                                    d["failure"], d["cycle_states"], tol))
        rows.append(row)
    return rows


def _ran(plan: Plan, results: dict) -> str:
    s, a = plan.scene, plan.a3c
    width = f"a periodic slice {s.slice_width:g} m wide" if s.slice else "the full bucket width"
    parts = [f"Experiment <b>{html.escape(plan.experiment)}</b>: DEM of the elevator head over "
             f"{width}, {s.buckets_measured} bucket(s) measured per run, belt speeds "
             f"{plan.env.speed_min:g}-{plan.env.speed_max:g} m/s in steps of {plan.env.speed_grid:g} m/s"]
    if "segmenter" in results:
        parts.append(f"a {results['segmenter'].model.upper()} segmenter of the window frames")
    if "a3c" in results:
        parts.append(f"A3C with {a.processes} process(es) x {a.episodes_per_process} episodes")
    if "dqn" in results:
        parts.append(f"a DQN baseline (Stable-Baselines3) of {plan.evaluation.dqn_steps} steps")
    if "evaluate" in results:
        parts.append(f"{len(results['evaluate'].rows)} evaluation scenario(s) with a brute-force "
                     f"sweep and a golden-section search beside the agents")
    if "sweep" in results:
        parts.append("the Appendix A speed sweep")
    return "<p>" + "; ".join(parts) + ".</p>"


def summary_section(plan: Plan, results: dict) -> str:
    """The summary box and the warnings box."""
    rows = summary_rows(plan, results)
    parts = ["<section class='summary'><h2>Summary</h2>", _ran(plan, results)]
    if rows:
        cols = [Col("scenario", "Scenario"), Col("material", "Material"),
                Col("psd", "PSD 3/1.5/0.5 cm [mass %]"),
                Col("speed", "Recommended belt speed [m/s]", speed),
                Col("share", "Outlet share there m_o/m_i [%]", percent),
                Col("a3c_end", "A3C end speed [m/s]", speed),
                Col("a3c_share", "A3C outlet share [%]", percent), Col("a3c", "A3C reached it")]
        if any("dqn" in r for r in rows):
            cols += [Col("dqn_end", "DQN end speed [m/s]", speed),
                     Col("dqn_share", "DQN outlet share [%]", percent), Col("dqn", "DQN reached it")]
        parts.append(table(cols, rows, "Recommended belt speed per scenario (the sweep's highest "
                                       "outlet share) and whether each agent reached it"))
        parts.append(f"<p class='note'>Reached: the greedy episode ended in success within one "
                     f"action ({largest_action(plan):g} m/s) of the recommended speed.</p>")
    elif "sweep" in results:
        sw = results["sweep"]
        best = max(sw.rows, key=lambda r: r["outlet_share"])
        parts.append(f"<p>Sweep of {html.escape(sw.material)}: the highest outlet share "
                     f"{percent(best['outlet_share'])} % is at {speed(best['speed'])} m/s.</p>")
    parts.append("</section>")
    warnings = [w for check in WARNINGS for w in check(plan, results)]
    if warnings:
        parts.append("<section class='warnings'><h2>Warnings</h2><ul>"
                     + "".join(f"<li>{w}</li>" for w in warnings) + "</ul></section>")
    return "\n".join(parts)


def _segmenter_warnings(plan: Plan, results: dict) -> list[str]:
    seg = results.get("segmenter")
    if seg is None:
        return []
    out, t3 = [], seg.table3
    if t3["shifted"]["dice"] < SHIFTED_DICE_MIN:
        out.append(f"<b>Segmenter:</b> dice on the shifted set (unseen sprites, paint, light, blur) "
                   f"is {t3['shifted']['dice']:.2f}, below {SHIFTED_DICE_MIN:g}: "
                   f"<b>do not use it on real frames</b>.")
    if t3["test"]["dice"] < TEST_DICE_MIN:
        use = " The agent's rewards were computed from its masks." if plan.vision.mask_source == "segmenter" else ""
        out.append(f"<b>Segmenter:</b> dice on the synthetic test set is {t3['test']['dice']:.2f}, "
                   f"below {TEST_DICE_MIN:g}: its masks are not to be trusted.{use}")
    return out


def _reward_warnings(plan: Plan, results: dict) -> list[str]:
    ag = getattr(results.get("evaluate"), "agreement", None)
    if not ag or ag.get("mean_abs_reward_diff") is None:
        return []
    if ag["mean_abs_reward_diff"] > REWARD_DIFF_MAX:
        return [f"<b>Reward:</b> from segmenter masks it differs from the ground-truth reward by "
                f"{ag['mean_abs_reward_diff']:.2f} per record on average (max "
                f"{ag['max_abs_reward_diff']:.2f}, {ag['n']} records), above {REWARD_DIFF_MAX:g}."]
    return []


def _agent_warnings(plan: Plan, results: dict) -> list[str]:
    out = []
    a3c = results.get("a3c")
    if a3c is not None and a3c.train_success_last20pct < TRAIN_SUCCESS_MIN:
        out.append(f"<b>A3C training:</b> success in the last 20 % of its episodes is "
                   f"{a3c.train_success_last20pct:.2f}, below {TRAIN_SUCCESS_MIN:g}: not converged.")
    for r in summary_rows(plan, results):
        for agent in ("a3c", "dqn"):
            if agent in r and not r[f"{agent}_success"]:    # a cycle or no success: a failure
                out.append(f"<b>{agent.upper()}</b> on {html.escape(str(r['scenario']))} "
                           f"({html.escape(str(r['material']))} {r['psd']}): recommended "
                           f"{speed(r['speed'])} m/s, {html.escape(r[agent])}.")
    return out


WARNINGS = [_segmenter_warnings, _reward_warnings, _agent_warnings]
"""Checks that each return warning lines (HTML) for the summary; append one for a new section."""
