"""Figures and tables of the training and evaluation (article Figs. 20-26, Table 4) as PNG,
CSV and an HTML fragment. Matplotlib with the Agg backend; every function writes one file and
returns its path."""
from __future__ import annotations

import csv
import html
import os
import pathlib
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from afrlift._atomic import atomic_path, write_text_atomic  # noqa: E402
from afrlift._plotting import legend_below  # noqa: E402
from afrlift.control.evaluate import EpisodeTrace  # noqa: E402
from afrlift.control.logs import read_csv  # noqa: E402
from afrlift.reward.overlay import draw_regions  # noqa: E402
from afrlift.reward.window import RewardRegions  # noqa: E402


def _save(fig, path) -> pathlib.Path:
    path = pathlib.Path(path)
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fig.savefig(fh, format="png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def _col(rows: Sequence[dict], name: str) -> np.ndarray:
    return np.array([float(r[name]) if r.get(name, "") not in ("", None) else np.nan for r in rows])


def running_mean(x: np.ndarray, window: int = 10) -> np.ndarray:
    """Mean of the last ``window`` values at each index (fewer at the start); shape of x."""
    x = np.asarray(x, dtype=float)
    c = np.cumsum(np.insert(x, 0, 0.0))
    idx = np.arange(1, x.size + 1)
    lo = np.maximum(0, idx - window)
    return (c[idx] - c[lo]) / (idx - lo)


def fig20_reward(steps_csv: str | os.PathLike, path: str | os.PathLike) -> pathlib.Path:
    """Fig. 20: reward earned against training step (all workers, arrival order)."""
    rows = read_csv(steps_csv)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(_col(rows, "global_step"), _col(rows, "reward"), ".", ms=2, alpha=0.6)
    ax.set(xlabel="training step", ylabel="reward", title="Training: earned reward")
    ax.axhline(2.0, color="grey", lw=0.5, ls="--")
    return _save(fig, path)


def fig21_22_losses(episodes_csv: str | os.PathLike, path_total: str | os.PathLike,
                    path_policy_value: str | os.PathLike, window: int = 10) -> list[pathlib.Path]:
    """Fig. 21 (total loss) and Fig. 22 (policy and value loss) per episode, each with its
    ``window``-episode running mean."""
    rows = read_csv(episodes_csv)
    ep = _col(rows, "global_episode")
    out = []
    fig, ax = plt.subplots(figsize=(7, 3.5))
    y = _col(rows, "loss_total")
    ax.plot(ep, y, color="C0", lw=0.8, label="total loss")
    ax.plot(ep, running_mean(y, window), color="C1", lw=1.5, label=f"mean of {window} episodes")
    ax.set(xlabel="episode", ylabel="loss", title="Training: overall loss")
    legend_below(ax)
    out.append(_save(fig, path_total))
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.5))
    for ax, name in zip(axes, ("loss_policy", "loss_value")):
        y = _col(rows, name)
        ax.plot(ep, y, color="C0", lw=0.8, label=name.replace("loss_", "") + " loss")
        ax.plot(ep, running_mean(y, window), color="C1", lw=1.5, label=f"mean of {window} episodes")
        ax.set(xlabel="episode", ylabel="loss")
        legend_below(ax)
    axes[0].set_title("policy loss")
    axes[1].set_title("value loss")
    out.append(_save(fig, path_policy_value))
    return out


def fig23_trace(trace: EpisodeTrace, path: str | os.PathLike) -> pathlib.Path:
    """Figs. 23/25: belt speed and inlet/outlet mass per bucket against evaluation step."""
    steps = np.arange(len(trace.speeds))
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(steps, trace.speeds, "o-", color="C0", label="belt speed")
    ax.set(xlabel="step", ylabel="belt speed [m/s]",
           title=f"{trace.scenario.name}: {trace.scenario.context.material}, PSD "
                 + "/".join(f"{100 * p:.0f}" for p in trace.scenario.context.psd) + " %")
    ax2 = ax.twinx()
    ax2.plot(steps, trace.m_i, "s--", color="C2", label="inlet m_i")
    ax2.plot(steps, trace.m_o, "^--", color="C3", label="outlet m_o")
    ax2.set_ylabel("mass per bucket [kg]")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    legend_below(ax, h1 + h2, l1 + l2)
    return _save(fig, path)


def fig24_snapshots(images: Sequence[np.ndarray], regions: RewardRegions, speeds: Sequence[float],
                    path: str | os.PathLike, masks: Sequence[np.ndarray] | None = None) -> pathlib.Path:
    """Figs. 24/26: frames of an evaluation (rendered by the vision stage) side by side with the
    reward window (green) and its red region drawn, titled by belt speed."""
    if len(images) != len(speeds) or not images:
        raise ValueError(f"need one speed per image and at least one image: {len(images)} images, "
                         f"{len(speeds)} speeds")
    fig, axes = plt.subplots(1, len(images), figsize=(3.2 * len(images), 2.6), squeeze=False)
    for k, (ax, img, v) in enumerate(zip(axes[0], images, speeds)):
        ax.imshow(draw_regions(img, regions, mask=None if masks is None else masks[k]))
        ax.set_title(f"{v:.2f} m/s")
        ax.axis("off")
    return _save(fig, path)


TABLE4_COLUMNS = ("scenario", "material", "psd", "initial_speed", "final_speed", "m_i", "m_o",
                  "success", "steps")


def table4_rows(traces: Sequence[EpisodeTrace]) -> list[dict]:
    """Table 4: PSD, initial and final speed, m_i and m_o at the final speed."""
    return [{"scenario": t.scenario.name, "material": t.scenario.context.material,
             "psd": "/".join(f"{100 * p:.0f}" for p in t.scenario.context.psd),
             "initial_speed": t.scenario.start_speed, "final_speed": t.final_speed,
             "m_i": t.m_i[-1], "m_o": t.m_o[-1], "success": t.success, "steps": t.steps}
            for t in traces]


def write_table(rows: Sequence[dict], csv_path: str | os.PathLike, html_path: str | os.PathLike,
                columns: Sequence[str] | None = None, caption: str = "") -> list[pathlib.Path]:
    """Rows as a CSV file and an HTML ``<table>`` fragment (floats to 4 significant digits)."""
    if not rows:
        raise ValueError("rows must contain at least one row")
    cols = list(columns or rows[0].keys())
    csv_path, html_path = pathlib.Path(csv_path), pathlib.Path(html_path)
    with atomic_path(csv_path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    fmt = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    parts = ["<table class=\"afrlift-table\">"]
    if caption:
        parts.append(f"<caption>{html.escape(caption)}</caption>")
    parts.append("<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr>")
    for r in rows:
        parts.append("<tr>" + "".join(f"<td>{html.escape(fmt(r.get(c, '')))}</td>" for c in cols)
                     + "</tr>")
    parts.append("</table>")
    write_text_atomic(html_path, "\n".join(parts) + "\n")
    return [csv_path, html_path]


def fig_selection(scores: Sequence[dict], selected: dict, path: str | os.PathLike) -> pathlib.Path:
    """The validation score of every snapshot against its episode, the ``selected`` entry of
    ``scores`` marked."""
    ep = np.array([s["episode"] for s in scores], dtype=float)
    sc = np.array([s["score"] for s in scores], dtype=float)
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.plot(ep, sc, "o-", ms=4)
    ax.plot(selected["episode"], selected["score"], "*", ms=14, color="tab:red",
            label=f"selected: episode {selected['episode']}")
    ax.set(xlabel="episode (all workers)", ylabel="validation score", ylim=(-0.02, 1.02),
           title="Snapshots scored greedily on the training contexts")
    ax.legend(loc="lower right")
    return _save(fig, path)
