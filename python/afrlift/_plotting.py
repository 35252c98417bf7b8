"""Matplotlib helpers shared by the figure modules (imported lazily, with matplotlib)."""
from __future__ import annotations


def legend_below(ax, handles=None, labels=None) -> None:
    """The legend under the axes, outside the data, in as few rows as fit (the figure is saved
    with ``bbox_inches='tight'``, which keeps it)."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.2),
                  ncol=min(len(handles), 3), fontsize=8, frameon=False)
