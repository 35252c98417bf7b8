"""Training curves as PNG files (analogues of the article's Figures 14-17)."""
from __future__ import annotations

import io
import os

from afrlift._atomic import write_bytes_atomic
from afrlift._plotting import legend_below


def _save(fig, path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    write_bytes_atomic(path, buf.getvalue())


def plot_curves(history: list[dict], out_dir: str | os.PathLike, title: str) -> tuple[str, str]:
    """Write ``loss.png`` (train and test BCE per epoch, Fig. 14/16) and ``dice.png`` (test dice
    and, where present, shifted-set dice per epoch, Fig. 15/17) into ``out_dir``."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    ep = [h["epoch"] for h in history]
    paths = (os.path.join(out_dir, "loss.png"), os.path.join(out_dir, "dice.png"))
    fig, ax = plt.subplots(figsize=(5, 3.4))
    ax.plot(ep, [h["train_loss"] for h in history], "o-", label="train")
    ax.plot(ep, [h["test_loss"] for h in history], "s-", label="test")
    ax.set_xlabel("epoch"); ax.set_ylabel("BCE loss"); ax.set_title(f"{title}: loss")
    ax.grid(alpha=0.3); legend_below(ax)
    _save(fig, paths[0]); plt.close(fig)
    fig, ax = plt.subplots(figsize=(5, 3.4))
    ax.plot(ep, [h["test_dice"] for h in history], "o-", label="test")
    extra = sorted({k for h in history for k in h if k.endswith("_dice") and k != "test_dice"})
    for k in extra:
        ax.plot(ep, [h.get(k, float("nan")) for h in history], "^--", label=k[:-5])
    ax.set_xlabel("epoch"); ax.set_ylabel("dice"); ax.set_title(f"{title}: dice")
    ax.grid(alpha=0.3); legend_below(ax)
    _save(fig, paths[1]); plt.close(fig)
    return paths
