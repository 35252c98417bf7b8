"""What the monitor writes: the overlay drawn on the camera frames, the CSV of the reward's
terms per frame, its plot and the report page."""
from __future__ import annotations

import csv
import html
import io
import os
import pathlib
from typing import Sequence

import cv2
import numpy as np

from afrlift._atomic import write_text_atomic
from afrlift.monitor.homography import WindowHomography
from afrlift.reward import RewardRegions, RewardTerms

CSV_COLUMNS = ("frame", "source_index", "time_s", "window_px", "red_px", "outlier_px", "share",
               "red_fraction", "empty", "branch", "reward")
MATERIAL_TINT = np.array([0, 255, 255], np.float32)     # cyan: not a colour of wood or paper
GREEN, RED = (0, 200, 0), (230, 0, 0)


def _box_polygon(hom: WindowHomography, box) -> np.ndarray:
    pts = np.array([[box.c0, box.r0], [box.c1, box.r0], [box.c1, box.r1], [box.c0, box.r1]], float)
    return np.round(hom.to_camera(pts)).astype(np.int32)


def draw_overlay(frame: np.ndarray, mask: np.ndarray, hom: WindowHomography, regions: RewardRegions,
                 terms: RewardTerms, label: str) -> np.ndarray:
    """The camera frame (H, W, 3) uint8 RGB with the mask (window image) mapped back onto it and
    tinted, the window outlined white, the reward window green, the red region red, and a label
    with R and the shares."""
    h, w = frame.shape[:2]
    inv = np.linalg.inv(hom.matrix.astype(np.float64))
    # window-image pixel centres -> camera pixel centres (the inverse of rectify's map)
    shift = np.array([[1, 0, 0.5], [0, 1, 0.5], [0, 0, 1]], np.float64)
    back = np.array([[1, 0, -0.5], [0, 1, -0.5], [0, 0, 1]], np.float64) @ inv @ shift
    cam_mask = cv2.warpPerspective(mask.astype(np.uint8) * 255, back, (w, h), flags=cv2.INTER_LINEAR) >= 128
    out = frame.astype(np.float32)
    out[cam_mask] = 0.45 * out[cam_mask] + 0.55 * MATERIAL_TINT
    out = np.clip(out, 0, 255).astype(np.uint8)
    thick = max(1, int(round(max(h, w) / 400)))
    window = np.round(np.asarray(hom.corners)).astype(np.int32)
    cv2.polylines(out, [window], True, (255, 255, 255), thick, cv2.LINE_AA)
    cv2.polylines(out, [_box_polygon(hom, regions.window)], True, GREEN, thick, cv2.LINE_AA)
    cv2.polylines(out, [_box_polygon(hom, regions.red)], True, RED, thick, cv2.LINE_AA)
    text = (f"{label}  R {terms.reward:+.3f} ({terms.branch})  share {terms.share:.2f}  "
            f"red {terms.red_fraction:.2f}")
    scale = max(0.35, min(w, h) / 900)
    cv2.putText(out, text, (8, int(24 * scale + 6)), cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0),
                thick + 2, cv2.LINE_AA)
    cv2.putText(out, text, (8, int(24 * scale + 6)), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255),
                thick, cv2.LINE_AA)
    return out


class OverlayVideo:
    """An overlay video written under a temporary name and renamed on :meth:`close` (a crash
    leaves no half-written file under the final name)."""

    def __init__(self, path: pathlib.Path, codec: str, fps: float, max_width: int) -> None:
        self.path = path
        self.tmp = path.with_name(f".{path.stem}.tmp{os.getpid()}{path.suffix}")
        self.codec, self.fps, self.max_width = codec, fps, max_width
        self._writer = None
        self.size: tuple[int, int] | None = None
        self.frames = 0

    def write(self, rgb: np.ndarray) -> None:
        h, w = rgb.shape[:2]
        if self._writer is None:
            k = min(1.0, self.max_width / w)
            self.size = (int(round(w * k)) // 2 * 2, int(round(h * k)) // 2 * 2)
            self._writer = cv2.VideoWriter(str(self.tmp), cv2.VideoWriter_fourcc(*self.codec),
                                           self.fps, self.size)
            if not self._writer.isOpened():
                raise RuntimeError(f"OpenCV cannot write {self.codec} video to {str(self.tmp)!r}")
        img = cv2.resize(rgb, self.size, interpolation=cv2.INTER_AREA) if (w, h) != self.size else rgb
        self._writer.write(cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
        self.frames += 1

    def close(self, keep: bool = True) -> None:
        if self._writer is not None:
            self._writer.release()
            self._writer = None
        if keep and self.tmp.exists():
            os.replace(self.tmp, self.path)
        elif self.tmp.exists():
            self.tmp.unlink()


def write_terms_csv(path: pathlib.Path, rows: Sequence[dict]) -> None:
    buf = io.StringIO()
    wr = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    wr.writeheader()
    for r in rows:
        wr.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in CSV_COLUMNS})
    write_text_atomic(path, buf.getvalue())


def plot_terms(path: pathlib.Path, rows: Sequence[dict], red_threshold: float) -> None:
    """Share in the window, red-region share and R against time (PNG)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from afrlift._atomic import atomic_path
    t = [r["time_s"] for r in rows]
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    a.plot(t, [r["share"] for r in rows], label="share outside the red region")
    a.plot(t, [r["red_fraction"] for r in rows], label="red-region share", color="tab:red")
    a.axhline(red_threshold, color="tab:red", ls=":", lw=1, label=f"penalty above {red_threshold:g}")
    a.set_ylabel("fraction of window pixels")
    a.set_ylim(-0.02, 1.02)
    a.legend(fontsize=8, loc="upper right")
    b.plot(t, [r["reward"] for r in rows], color="k")
    b.set_ylabel("R (Eq. 1, no mass check)")
    b.set_xlabel("time [s]")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fig.savefig(fh, format="png", dpi=100)
    plt.close(fig)


def write_report(path: pathlib.Path, summary: dict, samples: Sequence[str], plot: str) -> None:
    """A self-contained HTML page: the summary table, the reward plot and sample overlays."""
    rows = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>"
                   for k, v in summary.items())
    imgs = "".join(f'<figure><img src="{html.escape(s)}" style="max-width:100%"><figcaption>'
                   f"{html.escape(s)}</figcaption></figure>" for s in samples)
    page = (f"<!doctype html><html><head><meta charset='utf-8'><title>afrlift monitor</title></head>"
            f"<body><h1>Monitor: {html.escape(str(summary.get('input', '')))}</h1>"
            f"<table>{rows}</table><h2>Reward terms per frame</h2><img src='{html.escape(plot)}'>"
            f"<h2>Frames (mask cyan, window white, reward window green, red region red)</h2>{imgs}"
            f"</body></html>")
    write_text_atomic(path, page)


def figure19(path: pathlib.Path, panels: Sequence[tuple[str, np.ndarray, np.ndarray, np.ndarray]]) -> None:
    """The article's Fig. 19 for a real camera: per sample frame, the camera frame with the
    overlay, the window as the segmenter sees it (after the homography) and its mask."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from afrlift._atomic import atomic_path
    n = max(1, len(panels))
    fig, axes = plt.subplots(n, 3, figsize=(10, 3.2 * n), squeeze=False,
                             gridspec_kw={"width_ratios": [2, 1, 1]})
    for r, (label, overlay, window, mask) in enumerate(panels):
        for c, (img, title) in enumerate(((overlay, f"{label}: camera + overlay"), (window, "window (homography)"),
                                          (mask, "segmenter mask"))):
            axes[r, c].imshow(img, cmap=None if img.ndim == 3 else "gray")
            axes[r, c].set_title(title, fontsize=9)
            axes[r, c].axis("off")
    fig.suptitle("Fig. 19: the segmenter on the camera's frames", fontsize=10)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fig.savefig(fh, format="png", dpi=100)
    plt.close(fig)
