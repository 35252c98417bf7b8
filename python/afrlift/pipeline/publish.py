"""A stage's result into the run directory: its files (linked or copied from the cache),
tables and figures. ``publish(name, result, plan, done, out)`` returns the figures written."""
from __future__ import annotations

import pathlib
import shutil

from afrlift.pipeline import figures
from afrlift.pipeline.cache import link_or_copy
from afrlift.pipeline.plan import Plan, measure, reward_masks
from afrlift.pipeline.dqn import with_dqn
from afrlift.pipeline.results import write_json

SEGMENTER_CHECKPOINT = "segmenter/best.pt"
"""Where a run holds its segmenter's best checkpoint (a link into the cache)."""
MONITOR_DIR, MONITOR_FIGURE = "monitor", "fig19_monitor.png"
"""Where a run holds the camera's outputs, and the name of its Fig. 19 panel in ``figures/``."""
A3C_FILES = ("steps.csv", "episodes.csv", "summary.json", "config.json", "events.jsonl", "model.pt",
             "selection.json")


def _segmenter(res, plan: Plan, done: dict, out: pathlib.Path) -> list[str]:
    d = pathlib.Path(res.dir)
    if (d / "history.json").exists():
        shutil.copyfile(d / "history.json", out / "segmenter_history.json")
    link_or_copy(pathlib.Path(res.checkpoint), out / SEGMENTER_CHECKPOINT)
    return figures.segmenter_figures(res, plan.vision.samples, out / "figures")


def _monitor(res, plan: Plan, done: dict, out: pathlib.Path) -> list[str]:
    """The camera's outputs under ``out/monitor`` (where the report links them) and its Fig. 19
    panel into the report's figures."""
    src, dst = pathlib.Path(res.report).parent, out / MONITOR_DIR
    if src.resolve() != dst.resolve():
        shutil.copytree(src, dst, dirs_exist_ok=True)
    if res.figure is None:          # monitor.samples = 0: no frames shown
        return []
    link_or_copy(pathlib.Path(res.figure), out / "figures" / MONITOR_FIGURE)
    return [MONITOR_FIGURE]


def _agent(res, plan: Plan, done: dict, out: pathlib.Path) -> list[str]:
    d, a3c_out = pathlib.Path(res.dir), out / "a3c"
    a3c_out.mkdir(exist_ok=True)
    for name in A3C_FILES:
        if (d / name).exists():
            shutil.copyfile(d / name, a3c_out / name)
    if (d / "tensorboard").is_dir():   # rl.a3c.tensorboard: tensorboard --logdir <run>/a3c/tensorboard
        shutil.copytree(d / "tensorboard", a3c_out / "tensorboard", dirs_exist_ok=True)
    if res.selected:   # the weights the evaluation plays
        shutil.copyfile(res.selected, a3c_out / "selected.pt")
    return figures.agent_figures(res, out / "figures")


def _evaluation(res, plan: Plan, done: dict, out: pathlib.Path) -> list[str]:
    from afrlift.control import plots
    if plan.env.two_action:
        from afrlift.pipeline.report_2d import publish_2d
        return publish_2d(res, plan, out)
    ev_dir = out / "evaluation"
    ev_dir.mkdir(exist_ok=True)
    write_json(ev_dir / "traces.json", res.traces)
    write_json(ev_dir / "sweeps.json", res.sweeps)
    write_json(ev_dir / "searches.json", res.searches)
    plots.write_table(with_dqn(res.rows, done.get("dqn")), ev_dir / "comparison.csv",
                      ev_dir / "comparison.html",
                      caption="Agents (A3C, DQN) vs brute-force sweep and golden-section search")
    if res.table4:
        plots.write_table(res.table4, ev_dir / "table4.csv", ev_dir / "table4.html",
                          caption="Table 4 (this run)")
    return figures.evaluation_figures(res, measure(plan), reward_masks(plan, done.get("segmenter")),
                                      plan.evaluation.snapshots, out / "figures")


def _dqn(res, plan: Plan, done: dict, out: pathlib.Path) -> list[str]:
    from afrlift.control import plots
    d, dqn_out = pathlib.Path(res.dir), out / "dqn"
    dqn_out.mkdir(exist_ok=True)
    shutil.copyfile(d / "summary.json", dqn_out / "summary.json")
    link_or_copy(d / "weights.pt", dqn_out / "weights.pt")
    write_json(dqn_out / "traces.json", res.traces)
    if (d / "tensorboard").is_dir():   # evaluation.dqn_tensorboard
        shutil.copytree(d / "tensorboard", dqn_out / "tensorboard", dirs_exist_ok=True)
    if res.rows:
        plots.write_table(res.rows, dqn_out / "scenarios.csv", dqn_out / "scenarios.html",
                          caption="DQN baseline: greedy episode per scenario")
    return []


def _sweep(res, plan: Plan, done: dict, out: pathlib.Path) -> list[str]:
    from afrlift.control import plots
    d = out / "sweep"
    d.mkdir(exist_ok=True)
    plots.write_table(res.rows, d / "sweep.csv", d / "sweep.html",
                      caption=f"Appendix A: {res.material}, PSD {res.psd}")
    return figures.sweep_figures(res, out / "figures")


PUBLISHERS = {"segmenter": _segmenter, "monitor": _monitor, "a3c": _agent, "dqn": _dqn, "evaluate": _evaluation, "sweep": _sweep}


def publish(name: str, result, plan: Plan, done: dict, out: pathlib.Path) -> list[str]:
    (out / "figures").mkdir(parents=True, exist_ok=True)
    fn = PUBLISHERS.get(name)
    return fn(result, plan, done, out) if fn else []
