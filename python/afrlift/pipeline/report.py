"""report.html: this run's figures and Tables 1-4 beside the article's values.

One self-contained HTML file in the run directory, built from the stages' typed results;
figures are PNG files under ``figures/`` referenced by relative paths, so the directory can be
copied or zipped as a whole. One function per section.
"""
from __future__ import annotations

import html
import json
import pathlib

from afrlift.pipeline.plan import Plan

ARTICLE_TABLE1 = {  # Table 1 of the article
    "Resolution": ("496 x 320", "496 x 320"), "Training images": ("3380", "3380"),
    "Testing images": ("820", "820"), "Batch size": ("8", "8"), "Epochs": ("30", "68"),
    "Learning rate": ("1e-3", "1e-4"), "Optimizer": ("Adam", "Adam"), "Loss function": ("BCE", "BCE"),
    "Trainable parameters": ("31,037,633", "149,820,143"),
}
ARTICLE_TABLE2 = {"Processes (environments)": "10", "Episodes per process": "22",
                  "Max steps per episode": "25", "Learning rate": "1e-3", "Discount factor": "0.99",
                  "Hidden layers": "2", "Hidden neurons/layer": "32", "Optimizer": "Adam",
                  "Particle radii": "3, 1.5, 0.5 cm"}
ARTICLE_TABLE3 = {"Dice": (0.9725, 0.9736), "Precision": (0.9723, 0.9723), "IoU": (0.9644, 0.9665)}
ARTICLE_TABLE4 = {"wood": {"psd": "21/17/62", "initial_speed": 1.8, "final_speed": 1.05,
                           "m_i": "2.9301", "m_o": "2.7993"},
                  "paper": {"psd": "43/5/52", "initial_speed": 1.0, "final_speed": 1.5,
                            "m_i": "1.4779", "m_o": "1.4750"}}

FIGURE_CAPTIONS = {
    "fig14": "Fig. 14: UNET training and test loss", "fig15": "Fig. 15: UNET test dice per epoch",
    "fig16": "Fig. 16: TransUNET loss", "fig17": "Fig. 17: TransUNET dice",
    "fig18": "Fig. 18: synthetic test samples (image, ground truth, prediction)",
    "fig19": "Fig. 19 stand-in: the shifted set (no real photographs are shipped)",
    "fig20": "Fig. 20: earned reward during training", "fig21": "Fig. 21: overall loss",
    "fig22": "Fig. 22: policy and value loss", "fig23": "Fig. 23: wood evaluation trace",
    "fig24": "Fig. 24: wood evaluation snapshots (reward window green, red region red)",
    "fig25": "Fig. 25: paper evaluation trace", "fig26": "Fig. 26: paper evaluation snapshots",
    "front": "Outlet share against delivered mass flow over the 2-D sweep grid, with the "
             "agent's end point and its path over speed x infeed",
    "figA1": "Fig. A1: Appendix A speed sweep (wood)", "figA2": "Fig. A2: Appendix A speed sweep (paper)",
}

CSS = """body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #bbb;padding:3px 7px;font-size:13px}
th{background:#eee}caption{font-weight:bold;text-align:left;padding:3px}
figure{display:inline-block;margin:.5em;vertical-align:top;max-width:100%}
figure img{max-width:520px;border:1px solid #ccc}figcaption{font-size:12px;max-width:520px}
.note{color:#555;font-size:13px}code{background:#f4f4f4;padding:0 3px}"""


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _table(header: list[str], rows: list[list], caption: str = "") -> str:
    h = [f"<table><caption>{html.escape(caption)}</caption>" if caption else "<table>",
         "<tr>" + "".join(f"<th>{html.escape(str(c))}</th>" for c in header) + "</tr>"]
    for r in rows:
        h.append("<tr>" + "".join(f"<td>{html.escape(_fmt(c))}</td>" for c in r) + "</tr>")
    h.append("</table>")
    return "\n".join(h)


def _figure(name: str) -> str:
    cap = FIGURE_CAPTIONS.get(name.split("_")[0], name)
    if name.startswith("trace_"):
        cap = f"Evaluation trace of {name[6:-4]} (as Figs. 23/25)"
    return (f'<figure><img src="figures/{html.escape(name)}" alt="{html.escape(cap)}">'
            f"<figcaption>{html.escape(cap)}</figcaption></figure>")


def write_report(plan: Plan, results: dict, figures: dict, timings: dict,
                 out: pathlib.Path) -> pathlib.Path:
    """Write ``out/report.html``. ``results``: stage name -> result; ``figures``: stage name ->
    figure file names; ``timings``: stage name -> wall seconds."""
    parts = [_head(plan, out), _stages(plan, results, timings)]
    for name, section in SECTIONS:
        if name in results:
            parts.append(section(plan, results[name], results))
            parts += [_figure(f) for f in figures.get(name, []) if (out / "figures" / f).exists()]
    parts.append("</body></html>")
    path = out / "report.html"
    path.write_text("\n".join(parts), encoding="utf-8")
    return path


def _head(plan: Plan, out: pathlib.Path) -> str:
    e = html.escape(plan.experiment)
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>afrlift: {e}</title>"
            f"<style>{CSS}</style></head><body>\n<h1>afrlift run: {e}</h1>\n"
            f"<p class='note'>Output directory <code>{html.escape(str(out))}</code>. Resolved "
            f"config: <a href='config_resolved.yaml'>config_resolved.yaml</a>; metrics: "
            f"<a href='metrics.json'>metrics.json</a>. Cache: <code>{html.escape(str(plan.cache_dir))}"
            f"</code>.</p>")


def _stages(plan: Plan, results: dict, timings: dict) -> str:
    rows = []
    for name, d in timings.items():
        cached = getattr(results.get(name), "cached", None)
        extra = ""
        if name == "fill" and "fill" in results:
            extra = f"{results['fill'].simulated} simulated / {results['fill'].states} states"
        rows.append([name, round(d, 1), "" if cached is None else ("yes" if cached else "no"), extra])
    s = plan.scene
    return "\n".join([
        _table(["stage", "wall [s]", "cached", "notes"], rows, "Stages of this run"),
        f"<p class='note'>Scene: {'periodic slice ' + str(s.slice_width) + ' m' if s.slice else 'full width'}"
        f", {s.buckets_measured} bucket(s) measured per record, mode {s.mode}; "
        f"speed grid {plan.env.speed_grid} m/s over {plan.env.speed_min}-{plan.env.speed_max} m/s. "
        f"Masses are kg per bucket of the simulated width; the article's m_i/m_o (Table 4) are "
        f"of its own elevator.</p>"])


def _segmentation(plan: Plan, seg, results: dict) -> str:
    d, tc = plan.vision.data, seg.train_config
    mine = [f"{d.width} x {d.height}", d.train_images, d.test_images, tc["batch_size"],
            f"{seg.epochs_run} run of {tc['epochs']} ({seg.stopped_because})", tc["lr"], "Adam",
            "BCE", f"{seg.n_parameters:,}"]
    t3 = seg.table3
    return "\n".join([
        "<h2>Segmentation (Section 3.1)</h2>",
        _table(["", f"this run ({seg.model.upper()})", "article UNET", "article TransUNET"],
               [[k, m, *ARTICLE_TABLE1[k]] for k, m in zip(ARTICLE_TABLE1, mine)],
               "Table 1: DL training specifications"),
        _table(["metric", "this run: synthetic test", "this run: shifted set", "article UNET",
                "article TransUNET"],
               [[k, t3["test"][k.lower()], t3["shifted"][k.lower()], *ARTICLE_TABLE3[k]]
                for k in ARTICLE_TABLE3], "Table 3: DL evaluation results"),
        f"<p class='note'>Training {seg.train_seconds:.0f} s, best test dice {seg.best_dice:.4f} at "
        f"epoch {seg.best_epoch}; mixed precision: {html.escape(json.dumps(seg.amp))}. The shifted "
        f"set stands in for the article's real photographs.</p>"])


def _dataset(plan: Plan, ds, results: dict) -> str:
    return (f"<p class='note'>Dataset {ds.key}: {ds.records_train} training and {ds.records_test} "
            f"test records ({ds.frames_train} / {ds.frames_test} DEM window frames), rendered to "
            f"{ds.images[0]} / {ds.images[1]} / {ds.images[2]} (train / test / shifted) images.</p>")


def _rl(plan: Plan, a3c, results: dict) -> str:
    s, c = a3c.summary, plan.a3c
    mine = [c.processes, c.episodes_per_process, min(c.max_steps, plan.env.max_steps), c.lr, c.gamma,
            2, c.hidden, "Adam (shared)", ", ".join(f"{100 * r:g}" for r in plan.psd.radii) + " cm"]
    return "\n".join([
        "<h2>Reinforcement learning (Section 3.2)</h2>",
        _table(["", "this run", "article"], [[k, m, v] for (k, v), m in zip(ARTICLE_TABLE2.items(), mine)],
               "Table 2: RL training specifications"),
        f"<p class='note'>{s.get('episodes')} episodes, {s.get('env_steps')} env steps, "
        f"{s.get('optimizer_steps')} optimizer steps, {s.get('distinct_states')} distinct states "
        f"(= simulations needed), {s.get('worker_deaths')} worker deaths; success in the last 20 % "
        f"of training episodes {a3c.train_success_last20pct:.2f}. "
        f"Contexts: <code>{html.escape(repr(plan.contexts))[:400]}</code></p>"])


COMPARISON_COLUMNS = ("scenario", "material", "psd", "start_speed", "final_speed", "agent_success",
                      "agent_steps", "agent_failure", "agent_cycle_states", "agent_outlet_share",
                      "sweep_optimum_speed", "sweep_optimum_share",
                      "search_speed", "search_success", "search_simulations", "within_one_step",
                      "within_smallest_step", "sweep_lowest_success_speed",
                      "within_one_step_of_lowest_success")


def _table4(ev) -> str:
    rows = []
    for r in ev.table4:
        a = ARTICLE_TABLE4[r["material"]]
        rows.append([r["material"], r["psd"], a["psd"], r["initial_speed"], a["initial_speed"],
                     r["final_speed"], a["final_speed"], r["m_i"], a["m_i"], r["m_o"], a["m_o"],
                     r["success"], r["steps"]])
    if not rows:
        return ("<p class='note'>Table 4: no Table 4 scenario of a trained material in this run "
                "(article: wood 21/17/62 %, 1.8 -> 1.05 m/s; paper 43/5/52 %, 1.0 -> 1.5 m/s).</p>")
    return _table(["case", "PSD [%]", "article", "initial v", "article", "final v", "article",
                   "m_i [kg/bucket]", "article", "m_o [kg/bucket]", "article", "success", "steps"],
                  rows, "Table 4: RL testing (this run beside the article)")


def _evaluation(plan: Plan, ev, results: dict) -> str:
    if plan.env.two_action:     # belt speed x infeed rate: its own section
        from afrlift.pipeline.report_2d import evaluation_section_2d
        return evaluation_section_2d(plan, ev, _table)
    m, cols = ev.metrics, COMPARISON_COLUMNS
    parts = ["<h2>Evaluation</h2>", _table4(ev),
             _table(list(cols), [[r.get(k, "") for k in cols] for r in ev.rows],
                    "Agent beside the baselines (brute-force sweep, golden-section search)"),
             f"<p class='note'>Agent success {m['success_rate']:.2f}, final speed within one "
             f"action (the largest speed change) of the sweep optimum (its highest outlet share) "
             f"{m['within_one_step']:.2f}, within the smallest change "
             f"{m.get('within_smallest_step', float('nan')):.2f}, within one action of the "
             f"sweep's lowest successful speed "
             f"{m.get('within_one_step_of_lowest_success', float('nan')):.2f}, mean outlet share "
             f"{m['mean_outlet_share']:.3f} over {m['scenarios']} scenarios; the sweep finds a "
             f"successful speed in {m['sweep_success_rate']:.2f} of them, the search in "
             f"{m['search_success_rate']:.2f}.</p>"]
    cycles = [r for r in ev.rows if r.get("agent_cycle")]
    if cycles:   # a greedy policy that revisits a failing state loops there until truncation
        parts.append("<p class='note'><b>Cycles (failures):</b> " + "; ".join(
            f"{html.escape(str(r['scenario']))} ({r['material']} {r['psd']}): "
            f"{html.escape(str(r['agent_cycle_states']))} m/s" for r in cycles) + ".</p>")
    ag = ev.agreement
    if ag:
        parts.append(_table(["records", "mean |dR|", "max |dR|", "mean |d share|", "same branch",
                             "share correlation"],
                            [[ag["n"], ag["mean_abs_reward_diff"], ag["max_abs_reward_diff"],
                              ag["mean_abs_share_diff"], ag["branch_agreement"], ag["share_correlation"]]],
                            "Reward from segmenter masks vs ground-truth masks (Eq. 1)"))
    return "\n".join(parts)


SWEEP_COLUMNS = ("speed", "m_i", "m_o", "outlet_share", "fallback_share", "hood_share", "window_share",
                 "reward", "branch", "record_wall_s")


def _sweep(plan: Plan, sw, results: dict) -> str:
    return "\n".join(["<h2>Appendix A: speed sweep</h2>",
                      _table(list(SWEEP_COLUMNS), [[r[k] for k in SWEEP_COLUMNS] for r in sw.rows],
                             f"Appendix A sweep ({sw.mask_source} masks)")])


SECTIONS = (("segmenter", _segmentation), ("dataset", _dataset), ("a3c", _rl), ("evaluate", _evaluation),
            ("sweep", _sweep))
"""The report's sections in order, by the stage whose result they show."""
