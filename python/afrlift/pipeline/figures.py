"""Every figure of a run, drawn from the stages' typed results into ``<run>/figures``.

One function per stage result; each returns the file names it wrote (the report shows them
in that order). The article's figure numbers are kept in the names (fig14 ... fig26, figA1/A2).
"""
from __future__ import annotations

import pathlib
import shutil

import numpy as np

from afrlift._plotting import legend_below

from afrlift.pipeline.agent import AgentResult
from afrlift.pipeline.evaluation import EvaluationResult
from afrlift.pipeline.segmenter import SegmenterResult
from afrlift.pipeline.sweep import SweepResult

TRACE_FIGURES = {"table4_wood": ("fig23", "fig24"), "table4_paper": ("fig25", "fig26")}
"""The article's trace and snapshot figures of its two Table 4 cases, by scenario name."""
SWEEP_FIGURES = {"wood": "figA1", "paper": "figA2"}
"""The article's Appendix A figure of each material it swept."""
RANDOM_TRACES_SHOWN = 4


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


# ---- segmentation (Figs. 14-19) ------------------------------------------------------------
def segmenter_figures(seg: SegmenterResult, samples: int, figs: pathlib.Path) -> list[str]:
    """Loss and dice curves (Figs. 14/15 UNET, 16/17 TransUNET), test samples (Fig. 18) and
    the shifted set (the Fig. 19 stand-in)."""
    out = pathlib.Path(seg.dir)
    fig_a, fig_b = ("fig14_unet_loss.png", "fig15_unet_dice.png") if seg.model == "unet" else \
        ("fig16_transunet_loss.png", "fig17_transunet_dice.png")
    for src, dst in (("loss.png", fig_a), ("dice.png", fig_b)):
        if (out / src).exists():
            shutil.copyfile(out / src, figs / dst)
    root = pathlib.Path(seg.dataset_root)
    _samples(seg, root / "test", samples, figs / "fig18_samples.png",
             "Fig. 18 analogue: synthetic test samples")
    _samples(seg, root / "shifted", samples, figs / "fig19_shifted.png",
             "Fig. 19 stand-in: shifted set (unseen sprites, paint, light, blur), not real photos")
    return [fig_a, fig_b, "fig18_samples.png", "fig19_shifted.png"]


def _samples(seg: SegmenterResult, split: pathlib.Path, n: int, path: pathlib.Path, title: str) -> None:
    """The ``n`` test images with the most material: image, ground truth, prediction."""
    from afrlift.vision import Segmenter
    from afrlift.vision.dataset import load_arrays, load_manifest
    plt = _pyplot()
    x, y = load_arrays(load_manifest(split), "test")
    cov = y.reshape(len(y), -1).mean(1)
    ids = np.argsort(-cov)[:max(1, n)]
    threads = int(seg.train_config.get("num_threads", 1))
    pred = Segmenter.from_checkpoint(seg.checkpoint, num_threads=threads).predict(x[ids])
    fig, axes = plt.subplots(len(ids), 3, figsize=(9, 2.0 * len(ids)), squeeze=False)
    for r, i in enumerate(ids):
        for c, (img, t) in enumerate(((x[i], "image"), (y[i], "ground truth"),
                                      (pred[r], f"{seg.model.upper()} prediction"))):
            axes[r, c].imshow(img, cmap=None if img.ndim == 3 else "gray")
            axes[r, c].set_title(t, fontsize=9)
            axes[r, c].axis("off")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


# ---- reinforcement learning (Figs. 20-22) --------------------------------------------------
def agent_figures(agent: AgentResult, figs: pathlib.Path) -> list[str]:
    from afrlift.control import plots
    d = pathlib.Path(agent.dir)
    plots.fig20_reward(d / "steps.csv", figs / "fig20_reward.png")
    plots.fig21_22_losses(d / "episodes.csv", figs / "fig21_total_loss.png",
                          figs / "fig22_policy_value_loss.png")
    names = ["fig20_reward.png", "fig21_total_loss.png", "fig22_policy_value_loss.png"]
    if agent.selection:
        plots.fig_selection(agent.selection, agent.selected_snapshot, figs / "a3c_selection.png")
        names.append("a3c_selection.png")
    return names


# ---- evaluation (Figs. 23-26) --------------------------------------------------------------
def evaluation_figures(ev: EvaluationResult, measure, masks, snapshots: int,
                       figs: pathlib.Path) -> list[str]:
    """Table 4 traces and snapshots (Figs. 23-26), then the first random or training traces.
    ``measure`` and ``masks`` give the snapshots' records and masks."""
    from afrlift.control import plots
    from afrlift.control.evaluate import EpisodeTrace
    traces = [EpisodeTrace.from_dict(d) for d in ev.traces]
    names = []
    for tr in [t for t in traces if t.scenario.name.startswith("table4")]:
        mat = tr.scenario.context.material
        n_a, n_b = TRACE_FIGURES.get(tr.scenario.name, (f"trace_{tr.scenario.name}", "snapshots"))
        plots.fig23_trace(tr, figs / f"{n_a}_{mat}_trace.png")
        _snapshots(tr, measure, masks, snapshots, figs / f"{n_b}_{mat}_snapshots.png")
        names += [f"{n_a}_{mat}_trace.png", f"{n_b}_{mat}_snapshots.png"]
    for tr in [t for t in traces if not t.scenario.name.startswith("table4")][:RANDOM_TRACES_SHOWN]:
        plots.fig23_trace(tr, figs / f"trace_{tr.scenario.name}.png")
        names.append(f"trace_{tr.scenario.name}.png")
    return names


def _snapshots(trace, measure, masks, k: int, path: pathlib.Path) -> None:
    """Figs. 24/26: one frame per distinct speed of the trace, rendered, with the regions."""
    from afrlift.control import plots
    from afrlift.reward import regions_for_mask
    speeds = list(dict.fromkeys(round(v, 6) for v in trace.speeds))
    if len(speeds) > k:
        speeds = [speeds[int(round(i))] for i in np.linspace(0, len(speeds) - 1, k)]
    images, shown, regions, seg = [], [], None, []
    for v in speeds:
        rec = measure(trace.scenario.context, v)
        if not rec.frames:
            continue
        j = int(np.argmax([len(f) for f in rec.frames]))
        imgs, _ = masks.images_and_truth(rec)
        images.append(imgs[j])
        seg.append(masks(rec)[j])
        shown.append(v)
        regions = regions_for_mask(rec.window, imgs[j].shape[:2])
    if images:
        plots.fig24_snapshots(images, regions, shown, path, masks=seg)


# ---- Appendix A ----------------------------------------------------------------------------
def sweep_figures(sw: SweepResult, figs: pathlib.Path) -> list[str]:
    name = f"{SWEEP_FIGURES.get(sw.material, 'figA')}_{sw.material}_sweep.png"
    title = (f"{sw.material}, PSD " + "/".join(f"{100 * q:.0f}" for q in sw.psd)
             + f" % ({sw.mask_source} masks)")
    _sweep_plot(sw.rows, figs / name, title)
    return [name]


def _sweep_plot(rows, path, title) -> None:
    plt = _pyplot()
    v = [r["speed"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(v, [r["m_i"] for r in rows], "s-", color="C2", label="inlet m_i")
    ax.plot(v, [r["m_o"] for r in rows], "^-", color="C3", label="outlet m_o")
    ax.set(xlabel="belt speed [m/s]", ylabel="mass per bucket [kg]", title=title)
    ax2 = ax.twinx()
    ax2.plot(v, [100 * r["window_share"] for r in rows], "o--", color="C0",
             label="segmentation outside red [%]")
    ax2.plot(v, [100 * r["outlet_share"] for r in rows], "d:", color="C1", label="m_o / m_i [%]")
    ax2.set_ylabel("percent")
    ax2.set_ylim(-2, 102)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    legend_below(ax, h1 + h2, l1 + l2)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
