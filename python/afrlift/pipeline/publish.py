"""A stage's result into the run directory: its files (linked or copied from the cache),
tables and figures. ``publish(name, result, plan, done, out)`` returns the figures written."""
from __future__ import annotations

import pathlib
import shutil

from afrlift.pipeline import figures
from afrlift.pipeline.cache import link_or_copy
from afrlift.pipeline.plan import Plan, measure, reward_masks
from afrlift.pipeline.results import write_json

A3C_FILES = ("steps.csv", "episodes.csv", "summary.json", "config.json", "events.jsonl", "model.pt")


def _segmenter(res, plan: Plan, done: dict, out: pathlib.Path) -> list[str]:
    d = pathlib.Path(res.dir)
    if (d / "history.json").exists():
        shutil.copyfile(d / "history.json", out / "segmenter_history.json")
    link_or_copy(pathlib.Path(res.checkpoint), out / "segmenter" / "best.pt")
    return figures.segmenter_figures(res, plan.vision.samples, out / "figures")


def _agent(res, plan: Plan, done: dict, out: pathlib.Path) -> list[str]:
    d, a3c_out = pathlib.Path(res.dir), out / "a3c"
    a3c_out.mkdir(exist_ok=True)
    for name in A3C_FILES:
        if (d / name).exists():
            shutil.copyfile(d / name, a3c_out / name)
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
    plots.write_table(res.rows, ev_dir / "comparison.csv", ev_dir / "comparison.html",
                      caption="Agent vs brute-force sweep and golden-section search")
    if res.table4:
        plots.write_table(res.table4, ev_dir / "table4.csv", ev_dir / "table4.html",
                          caption="Table 4 (this run)")
    return figures.evaluation_figures(res, measure(plan), reward_masks(plan, done.get("segmenter")),
                                      plan.evaluation.snapshots, out / "figures")


def _sweep(res, plan: Plan, done: dict, out: pathlib.Path) -> list[str]:
    from afrlift.control import plots
    d = out / "sweep"
    d.mkdir(exist_ok=True)
    plots.write_table(res.rows, d / "sweep.csv", d / "sweep.html",
                      caption=f"Appendix A: {res.material}, PSD {res.psd}")
    return figures.sweep_figures(res, out / "figures")


PUBLISHERS = {"segmenter": _segmenter, "a3c": _agent, "evaluate": _evaluation, "sweep": _sweep}


def publish(name: str, result, plan: Plan, done: dict, out: pathlib.Path) -> list[str]:
    (out / "figures").mkdir(parents=True, exist_ok=True)
    fn = PUBLISHERS.get(name)
    return fn(result, plan, done, out) if fn else []
