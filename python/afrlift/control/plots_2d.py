"""Figures of the two-action problem: the outlet share against the delivered mass flow over a
2-D sweep's grid (the front the agent trades on) with the agent's end point, and the agent's
path over the (speed, infeed) plane."""
from __future__ import annotations

import os
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from afrlift.control.baselines_2d import Sweep2DResult  # noqa: E402
from afrlift.control.evaluate import EpisodeTrace  # noqa: E402
from afrlift.control.plots import _save  # noqa: E402


def fig_front(sweep: Sweep2DResult, trace: EpisodeTrace | None, path: str | os.PathLike,
              title: str = "", success_ratio: float = 0.95) -> pathlib.Path:
    """Left: outlet share against delivered mass flow [kg/s] of every grid point (colour: belt
    speed, marker: infeed rate), the feasibility line m_o = ``success_ratio`` m_i, the sweep's
    best feasible point and the agent's end point. Right: the agent's path over speed x infeed
    on the feasible map."""
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    markers = "osD^vP*X"
    sc = None
    for i, r in enumerate(sweep.infeed_rates):
        sc = ax.scatter(sweep.mass_flow[i], sweep.outlet_share[i], c=sweep.speeds, cmap="viridis",
                        vmin=float(sweep.speeds.min()), vmax=float(sweep.speeds.max()),
                        marker=markers[i % len(markers)], s=36, edgecolors="k", linewidths=0.3,
                        label=f"infeed {r:.2f} m/s")
    ax.axhline(success_ratio, color="crimson", lw=1, ls="--", label=f"m_o = {success_ratio} m_i")
    if np.isfinite(sweep.best_mass_flow):
        ax.scatter([sweep.best_mass_flow], [sweep.best_share], s=160, facecolors="none",
                   edgecolors="crimson", linewidths=1.5, label="sweep: best feasible")
    if trace is not None:
        ax.scatter([trace.mass_flow[-1]], [trace.outlet_share[-1]], marker="*", s=260, c="orange",
                   edgecolors="k", zorder=5, label="agent: end point")
    ax.set_xlabel("delivered mass flow into the chute [kg/s]")
    ax.set_ylabel("outlet share m_o / m_i")
    ax.legend(fontsize=7, loc="lower left")
    if sc is not None:
        fig.colorbar(sc, ax=ax, label="belt speed [m/s]")
    ext = [sweep.speeds[0], sweep.speeds[-1], sweep.infeed_rates[0], sweep.infeed_rates[-1]]
    ax2.imshow(sweep.success.astype(float), origin="lower", aspect="auto", cmap="Greens",
               vmin=0, vmax=1.5, extent=ext, alpha=0.8, interpolation="nearest")
    if trace is not None:
        ax2.plot(trace.speeds, trace.infeed_rates, "-o", color="orange", ms=4, lw=1.2)
        ax2.plot([trace.speeds[0]], [trace.infeed_rates[0]], "s", color="k", ms=6, label="start")
        ax2.plot([trace.speeds[-1]], [trace.infeed_rates[-1]], "*", color="orange", ms=14,
                 markeredgecolor="k", label="end")
        ax2.legend(fontsize=7)
    ax2.set_xlabel("belt speed [m/s]")
    ax2.set_ylabel("infeed rate [m/s]")
    ax2.set_title("feasible (green) on the sweep grid; agent's path", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)
