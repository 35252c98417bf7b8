"""report.html: a summary for the engineer, then this run's figures and Tables 1-4 beside the
article's values.

One self-contained HTML file in the run directory, built from the stages' typed results;
figures are PNG files under ``figures/`` referenced by relative paths, so the directory can be
copied or zipped as a whole. The summary and warnings come first (:mod:`report_summary`), then
one section per entry of :data:`SECTIONS`.

Adding a section: write ``section(plan, result, results) -> str`` (HTML; "" shows nothing) for
the stage whose result it reads and add ``(stage name, section)`` to :data:`SECTIONS` where it
belongs; several sections may read one stage (the stage's figures follow the last of them). A
check that should warn at the top goes into :data:`report_summary.WARNINGS`.
"""
from __future__ import annotations

import html
import json
import pathlib

from afrlift.pipeline.dqn import with_dqn
from afrlift.pipeline.plan import Plan
from afrlift.pipeline.publish import MONITOR_DIR, SEGMENTER_CHECKPOINT
from afrlift.pipeline.report_html import CSS, Col, figure, grid, percent, psd_text, ratio, speed, table
from afrlift.pipeline.report_summary import summary_section

ARTICLE_TABLE1 = {  # Table 1 of the article
    "Resolution [px]": ("496 x 320", "496 x 320"), "Training images": ("3380", "3380"),
    "Testing images": ("820", "820"), "Batch size [images]": ("8", "8"), "Epochs": ("30", "68"),
    "Learning rate": ("1e-3", "1e-4"), "Optimizer": ("Adam", "Adam"), "Loss function": ("BCE", "BCE"),
    "Trainable parameters": ("31,037,633", "149,820,143"),
}
ARTICLE_TABLE2 = {"Processes (environments)": "10", "Episodes per process": "22",
                  "Max steps per episode": "25", "Learning rate": "1e-3", "Discount factor": "0.99",
                  "Hidden layers": "2", "Hidden neurons/layer": "32", "Optimizer": "Adam",
                  "Particle radii [cm]": "3, 1.5, 0.5"}
ARTICLE_TABLE3 = {"Dice": (0.9725, 0.9736), "Precision": (0.9723, 0.9723), "IoU": (0.9644, 0.9665)}
ARTICLE_TABLE4 = {"wood": {"psd": "21/17/62", "initial_speed": 1.8, "final_speed": 1.05,
                           "m_i": 2.9301, "m_o": 2.7993},
                  "paper": {"psd": "43/5/52", "initial_speed": 1.0, "final_speed": 1.5,
                            "m_i": 1.4779, "m_o": 1.4750}}

FIGURE_CAPTIONS = {
    "fig14": "Fig. 14: UNET training and test loss", "fig15": "Fig. 15: UNET test dice per epoch",
    "fig16": "Fig. 16: TransUNET loss", "fig17": "Fig. 17: TransUNET dice",
    "fig18": "Fig. 18: synthetic test samples (image, ground truth, prediction)",
    "fig19": "Fig. 19 stand-in: the shifted set (no real photographs are shipped)",
    "fig19_monitor": "Fig. 19 on the camera's frames: camera with the mask (cyan), window, reward "
                     "window and red region; the window after the homography; the segmenter's mask",
    "fig20": "Fig. 20: earned reward during training", "fig21": "Fig. 21: overall loss",
    "fig22": "Fig. 22: policy and value loss", "fig23": "Fig. 23: wood evaluation trace",
    "a3c_selection": "The training's snapshots scored greedily on the training contexts; the "
                     "evaluation plays the starred one",
    "fig24": "Fig. 24: wood evaluation snapshots (reward window green, red region red)",
    "fig25": "Fig. 25: paper evaluation trace", "fig26": "Fig. 26: paper evaluation snapshots",
    "front": "Outlet share against delivered mass flow over the 2-D sweep grid, with the "
             "agent's end point and its path over speed x infeed",
    "figA1": "Fig. A1: Appendix A speed sweep (wood)", "figA2": "Fig. A2: Appendix A speed sweep (paper)",
}
STAGE_HEADERS = ("Stage", "Wall time [s]", "From cache", "Notes")


def _figure(name: str) -> str:
    cap = FIGURE_CAPTIONS.get(name.rsplit(".", 1)[0]) or FIGURE_CAPTIONS.get(name.split("_")[0], name)
    if name.startswith("trace_"):
        cap = f"Evaluation trace of {name[6:-4]} (as Figs. 23/25)"
    return figure(name, cap)


def write_report(plan: Plan, results: dict, figures: dict, timings: dict,
                 out: pathlib.Path) -> pathlib.Path:
    """Write ``out/report.html``. ``results``: stage name -> result; ``figures``: stage name ->
    figure file names; ``timings``: stage name -> wall seconds."""
    parts = [_head(plan, out), summary_section(plan, results), _stages(plan, results, timings)]
    for k, (name, section) in enumerate(SECTIONS):
        if name not in results:
            continue
        parts.append(section(plan, results[name], results))
        if all(other != name for other, _ in SECTIONS[k + 1:]):    # the stage's last section
            parts += [_figure(f) for f in figures.get(name, []) if (out / "figures" / f).exists()]
    parts.append("</body></html>")
    path = out / "report.html"
    path.write_text("\n".join(p for p in parts if p), encoding="utf-8")
    return path


def _head(plan: Plan, out: pathlib.Path) -> str:
    e = html.escape(plan.experiment)
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>afrlift: {e}</title>"
            f"<style>{CSS}</style></head><body>\n<h1>afrlift run: {e}</h1>\n"
            f"<p class='note'>Output directory <code>{html.escape(str(out))}</code>. Resolved "
            f"config: <a href='config_resolved.yaml'>config_resolved.yaml</a>; metrics: "
            f"<a href='metrics.json'>metrics.json</a>. Cache: <code>{html.escape(str(plan.cache_dir))}"
            f"</code>.</p>")


def _stage_note(name: str, res) -> str:
    if name == "fill":
        return f"{res.simulated} simulated of {res.states} states"
    if name == "a3c":
        return f"{res.summary.get('episodes')} episodes, {res.summary.get('distinct_states')} distinct states"
    if name == "dqn":
        return f"{res.summary.get('timesteps')} steps, {res.summary.get('n_simulations')} distinct states"
    if name == "monitor":
        return f"{res.n_frames} camera frames, mean R {res.mean_reward:+.3f}"
    return ""


def _stages(plan: Plan, results: dict, timings: dict) -> str:
    rows = []
    for name, d in timings.items():
        res = results.get(name)
        cached = getattr(res, "cached", None)
        if name == "fill" and res is not None:      # a count of records, not a flag
            cached = f"{res.cached} of {res.states} records"
        rows.append([name, round(d, 1), "–" if cached is None else cached,
                     _stage_note(name, res) if res is not None else ""])
    s = plan.scene
    width = f"periodic slice {s.slice_width:g} m wide" if s.slice else "full width"
    return "\n".join([
        "<h2>Stages of this run</h2>", grid(STAGE_HEADERS, rows),
        f"<p class='note'>Scene: {width}, {s.buckets_measured} bucket(s) measured per record, "
        f"mode {html.escape(s.mode)}; speed grid {plan.env.speed_grid:g} m/s over "
        f"{plan.env.speed_min:g}-{plan.env.speed_max:g} m/s. Masses are kg per bucket of the "
        f"simulated width; the article's m_i/m_o (Table 4) are of its own elevator, so compare "
        f"the ratio m_o/m_i.</p>"])


def _amp_text(amp: dict) -> str:
    """The segmenter's precision, e.g. ``float32 on cpu (amp='off')``."""
    return (f"{amp.get('dtype', '?')} on {amp.get('device', '?')}"
            + (f" ({amp['reason']})" if amp.get("reason") else ""))


def _segmentation(plan: Plan, seg, results: dict) -> str:
    d, tc = plan.vision.data, seg.train_config
    mine = [f"{d.width} x {d.height}", d.train_images, d.test_images, tc["batch_size"],
            f"{seg.epochs_run} run of {tc['epochs']} ({seg.stopped_because})", tc["lr"], "Adam",
            "BCE", f"{seg.n_parameters:,}"]
    t3 = seg.table3
    return "\n".join([
        "<h2>Segmentation (Section 3.1)</h2>",
        grid(["", f"This run ({seg.model.upper()})", "Article UNET", "Article TransUNET"],
             [[k, m, *ARTICLE_TABLE1[k]] for k, m in zip(ARTICLE_TABLE1, mine)],
             "Table 1: DL training specifications"),
        grid(["Metric [-]", "This run: synthetic test", "This run: shifted set", "Article UNET",
              "Article TransUNET"],
             [[k, t3["test"][k.lower()], t3["shifted"][k.lower()], *ARTICLE_TABLE3[k]]
              for k in ARTICLE_TABLE3], "Table 3: DL evaluation results"),
        f"<p class='note'>Training {seg.train_seconds:.0f} s, best test dice {seg.best_dice:.4f} at "
        f"epoch {seg.best_epoch}; precision {html.escape(_amp_text(seg.amp))}. The shifted set "
        f"stands in for the article's real photographs.</p>"])


def _camera(plan: Plan, mon, results: dict) -> str:
    """The camera's part of Fig. 19 (its panel follows): what the monitor read, the mean of
    Eq. (1) over its frames, and links to its own page, terms.csv and their plot."""
    cfg, d = plan.monitor, MONITOR_DIR
    ckpt = (f"the run's own segmenter (<a href='{SEGMENTER_CHECKPOINT}'>{SEGMENTER_CHECKPOINT}</a>)"
            if cfg.own_segmenter else f"<code>{html.escape(cfg.monitor.checkpoint)}</code>")
    branches = ", ".join(f"{html.escape(str(k))} {v}" for k, v in sorted(mon.branches.items()))

    def link(path, text: str) -> str:
        return f"<a href='{d}/{html.escape(pathlib.Path(path).name)}'>{html.escape(text)}</a>"
    return (f"<h3>Fig. 19 on a camera</h3>\n<p class='note'>{mon.n_frames} frames of "
            f"<code>{html.escape(cfg.monitor.input)}</code>, rectified to {mon.image_size[1]} x "
            f"{mon.image_size[0]} px through the homography of monitor.window_corners, through "
            f"{ckpt}: mean R {mon.mean_reward:+.3f} (Eq. 1 without the mass check, belt speed "
            f"{cfg.monitor.belt_speed:g} m/s; frames per branch: {branches}), share outside the red "
            f"region {percent(mon.mean_share)} %, red-region share {percent(mon.mean_red_fraction)} %, "
            f"segmenter {mon.segmenter_ms_per_frame:.1f} CPU ms per frame. The monitor's page: "
            f"{link(mon.report, 'monitor/report.html')}; the reward's terms per frame: "
            f"{link(mon.terms_csv, 'terms.csv')} and {link(mon.plot, 'their plot')}; "
            f"{link(mon.overlay_video, 'the overlay video')}.</p>")


def _dataset(plan: Plan, ds, results: dict) -> str:
    return (f"<p class='note'>Dataset {ds.key}: {ds.records_train} training and {ds.records_test} "
            f"test records ({ds.frames_train} / {ds.frames_test} DEM window frames), rendered to "
            f"{ds.images[0]} / {ds.images[1]} / {ds.images[2]} (train / test / shifted) images.</p>")


def _contexts(plan: Plan) -> str:
    if plan.training_contexts:
        return table([Col("material", "Material"), Col("psd", "PSD 3/1.5/0.5 cm [mass %]"),
                      Col("infeed", "Infeed rate [m/s]")],
                     [{"material": c.material, "psd": psd_text(c.psd), "infeed": c.infeed_rate}
                      for c in plan.training_contexts], "Training contexts (drawn uniformly)")
    cx = plan.rl_contexts
    return (f"<p class='note'>Training contexts: {html.escape(', '.join(cx.materials))}, PSDs drawn "
            f"from a Dirichlet distribution ({html.escape(cx.kind)}).</p>")


def _rl(plan: Plan, a3c, results: dict) -> str:
    s, c = a3c.summary, plan.a3c
    mine = [c.processes, c.episodes_per_process, min(c.max_steps, plan.env.max_steps), c.lr, c.gamma,
            2, c.hidden, "Adam (shared)", ", ".join(f"{100 * r:g}" for r in plan.psd.radii)]
    return "\n".join([
        "<h2>Reinforcement learning (Section 3.2)</h2>",
        grid(["", "This run", "Article"], [[k, m, v] for (k, v), m in zip(ARTICLE_TABLE2.items(), mine)],
             "Table 2: RL training specifications"),
        _contexts(plan), _agents(plan, results),
        f"<p class='note'>A3C: {s.get('episodes')} episodes, {s.get('env_steps')} env steps, "
        f"{s.get('optimizer_steps')} optimizer steps, {s.get('worker_deaths')} worker deaths.</p>",
        _selection_note(a3c)])


def _selection_note(a3c) -> str:
    """Which snapshot of which training the evaluation plays (``rl.a3c.snapshot_every``)."""
    best = a3c.selected_snapshot
    if best is None:
        return ""
    runs = "; ".join(f"seed {t['seed']}: best {t['best_score']:.2f}" for t in a3c.trainings)
    return (f"<p class='note'>The evaluation plays the snapshot of episode {best['episode']} "
            f"(validation score {best['score']:.2f} on the training contexts; final weights "
            f"{a3c.selection[-1]['score']:.2f}). Trainings: {html.escape(runs)}.</p>")


AGENT_COLS = (Col("agent", "Agent"), Col("budget", "Training budget"),
              Col("episodes", "Training episodes"), Col("steps", "Training env steps"),
              Col("states", "Distinct states in training (= simulations) [count]"),
              Col("train_success", "Training success (A3C: last 20 % of episodes; DQN: all) [%]", percent),
              Col("success", "Evaluation success [%]", percent),
              Col("share", "Mean outlet share m_o/m_i [%]", percent),
              Col("eval_states", "Distinct states its greedy episodes visited [count]"))


def visited_states(traces: list) -> int:
    """Distinct (context, speed) states of greedy traces (``EpisodeTrace.to_dict()``)."""
    return len({(json.dumps(t["scenario"]["context"], sort_keys=True), round(float(v), 6))
                for t in traces for v in t["speeds"]})


def _agents(plan: Plan, results: dict) -> str:
    """A3C beside the DQN baseline: cost of training and result of the greedy evaluation."""
    a3c, ev, dqn = results.get("a3c"), results.get("evaluate"), results.get("dqn")
    rows = []
    if a3c is not None:
        s = a3c.summary
        rows.append({"agent": "A3C", "budget": f"{plan.a3c.processes} x {plan.a3c.episodes_per_process} episodes",
                     "episodes": s.get("episodes"), "steps": s.get("env_steps"),
                     "states": s.get("distinct_states"), "train_success": a3c.train_success_last20pct,
                     **({"success": ev.metrics.get("success_rate"), "share": ev.metrics.get("mean_outlet_share"),
                         "eval_states": visited_states(ev.traces)} if ev is not None else {})})
    if dqn is not None:
        s = dqn.summary
        rows.append({"agent": "DQN (Stable-Baselines3)", "budget": f"{s.get('timesteps')} steps",
                     "episodes": s.get("episodes"), "steps": s.get("timesteps"),
                     "states": s.get("n_simulations"),
                     "train_success": s["successes"] / s["episodes"] if s.get("episodes") else None,
                     "success": dqn.metrics["success_rate"], "share": dqn.metrics["mean_outlet_share"],
                     "eval_states": visited_states(dqn.traces)})
    return table(AGENT_COLS, rows, "Agents: training cost and evaluation") if rows else ""


TABLE4_COLS = (Col("material", "Case"), Col("psd", "PSD [mass %]"), Col("a_psd", "Article PSD"),
               Col("initial_speed", "Initial speed [m/s]", speed), Col("a_initial", "Article", speed),
               Col("final_speed", "Final speed [m/s]", speed), Col("a_final", "Article", speed),
               Col("m_i", "m_i [kg/bucket, simulated width]"), Col("m_o", "m_o [kg/bucket, simulated width]"),
               Col("ratio", "m_o/m_i [-]", ratio), Col("a_ratio", "Article m_o/m_i", ratio),
               Col("a_m", "Article m_i / m_o [kg/bucket]"), Col("success", "Success"),
               Col("steps", "Steps"))


def _table4(plan: Plan, ev) -> str:
    rows = []
    for r in ev.table4:
        a = ARTICLE_TABLE4[r["material"]]
        rows.append({**r, "a_psd": a["psd"], "a_initial": a["initial_speed"], "a_final": a["final_speed"],
                     "ratio": r["m_o"] / r["m_i"] if r["m_i"] else float("nan"),
                     "a_ratio": a["m_o"] / a["m_i"], "a_m": f"{a['m_i']} / {a['m_o']}"})
    if not rows:
        return ("<p class='note'>Table 4: no Table 4 scenario of a trained material in this run "
                "(article: wood 21/17/62 %, 1.8 -> 1.05 m/s, m_o/m_i 0.955; paper 43/5/52 %, "
                "1.0 -> 1.5 m/s, m_o/m_i 0.998).</p>")
    s = plan.scene
    width = f"a {100 * s.slice_width:g} cm slice" if s.slice else "the full bucket width"
    return (table(TABLE4_COLS, rows, "Table 4: RL testing (this run beside the article)")
            + f"<p class='note'>Our masses are kg per bucket of {width}; compare the ratio m_o/m_i "
              f"with the article's.</p>")


AGENT_ROW_COLS = (Col("scenario", "Scenario"), Col("material", "Material"),
                  Col("psd", "PSD 3/1.5/0.5 cm [mass %]"), Col("start_speed", "Start speed [m/s]", speed),
                  Col("final_speed", "A3C end speed [m/s]", speed),
                  Col("agent_outlet_share", "A3C outlet share [%]", percent),
                  Col("agent_success", "A3C success"), Col("agent_steps", "A3C steps"),
                  Col("agent_failure", "A3C failure"), Col("agent_cycle_states", "A3C cycle [m/s]"),
                  Col("agent_simulations", "A3C states visited [count]"),
                  Col("dqn_final_speed", "DQN end speed [m/s]", speed),
                  Col("dqn_outlet_share", "DQN outlet share [%]", percent),
                  Col("dqn_success", "DQN success"), Col("dqn_steps", "DQN steps"),
                  Col("dqn_failure", "DQN failure"), Col("dqn_simulations", "DQN states visited [count]"))
BASELINE_COLS = (Col("scenario", "Scenario"),
                 Col("sweep_optimum_speed", "Sweep optimum speed [m/s]", speed),
                 Col("sweep_optimum_share", "Sweep optimum outlet share [%]", percent),
                 Col("sweep_lowest_success_speed", "Lowest successful speed [m/s]", speed),
                 Col("sweep_simulations", "Sweep simulations [count]"),
                 Col("search_speed", "Golden-section speed [m/s]", speed),
                 Col("search_share", "Golden-section outlet share [%]", percent),
                 Col("search_success", "Golden-section success"),
                 Col("search_simulations", "Golden-section simulations [count]"),
                 Col("within_one_step", "A3C within one action of the optimum"),
                 Col("within_smallest_step", "A3C within the smallest action of the optimum"),
                 Col("within_one_step_of_lowest_success", "A3C within one action of the lowest success"))


def speed_rows(ev) -> list:
    """The evaluation's rows of belt-speed scenarios (those with a sweep optimum); rows of
    another kind of evaluation are left to that evaluation's own section."""
    return [r for r in ev.rows if "sweep_optimum_speed" in r]


def _evaluation(plan: Plan, ev, results: dict) -> str:
    if plan.env.two_action:     # belt speed x infeed rate: its own section
        from afrlift.pipeline.report_2d import evaluation_section_2d
        return evaluation_section_2d(plan, ev, grid)
    m, nan = ev.metrics, float("nan")
    rows = with_dqn(speed_rows(ev), results.get("dqn"))
    parts = ["<h2>Evaluation</h2>", _table4(plan, ev)]
    if rows:
        cols = [c for c in AGENT_ROW_COLS if not c.key.startswith("dqn_") or "dqn" in results]
        parts += [table(cols, rows, "Agents per scenario (greedy episodes)"),
                  table(BASELINE_COLS, rows, "Baselines per scenario (brute-force sweep, golden-section search)"),
                  f"<p class='note'>A3C success {percent(m.get('success_rate', nan))} %, end speed within "
                  f"one action (the largest speed change) of the sweep optimum in "
                  f"{percent(m.get('within_one_step', nan))} %, within the smallest change in "
                  f"{percent(m.get('within_smallest_step', nan))} %, mean outlet share "
                  f"{percent(m.get('mean_outlet_share', nan))} % over {len(rows)} scenarios; the sweep "
                  f"finds a successful speed in {percent(m.get('sweep_success_rate', nan))} % of them, "
                  f"the search in {percent(m.get('search_success_rate', nan))} %.</p>"]
    ag = ev.agreement
    if ag:
        parts.append(grid(["Records", "Mean |dR| [-]", "Max |dR| [-]", "Mean |d share| [-]",
                           "Same branch [-]", "Share correlation [-]"],
                          [[ag["n"], ag["mean_abs_reward_diff"], ag["max_abs_reward_diff"],
                            ag["mean_abs_share_diff"], ag["branch_agreement"], ag["share_correlation"]]],
                          "Reward from segmenter masks vs ground-truth masks (Eq. 1)"))
    return "\n".join(parts)


SWEEP_COLS = (Col("speed", "Belt speed [m/s]", speed), Col("m_i", "m_i [kg/bucket]"),
              Col("m_o", "m_o [kg/bucket]"), Col("outlet_share", "Outlet share m_o/m_i [%]", percent),
              Col("fallback_share", "Fall-back share [%]", percent), Col("hood_share", "Hood share [%]", percent),
              Col("window_share", "Segmentation outside red [%]", percent), Col("reward", "Reward Eq. (1) [-]"),
              Col("branch", "Eq. (1) branch"), Col("record_wall_s", "Record wall time [s]"))


def _sweep(plan: Plan, sw, results: dict) -> str:
    return "\n".join(["<h2>Appendix A: speed sweep</h2>",
                      table(SWEEP_COLS, sw.rows, f"Appendix A sweep of {sw.material}, PSD "
                                                 f"{psd_text(sw.psd)} % ({sw.mask_source} masks)")])


SECTIONS = [("segmenter", _segmentation), ("monitor", _camera), ("dataset", _dataset), ("a3c", _rl), ("evaluate", _evaluation),
            ("sweep", _sweep)]
"""The report's sections in order: (name of the stage whose result it shows, section function)."""
