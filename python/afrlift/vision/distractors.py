"""Things on the casing that are not material: weld seams and sheet joints, dust streaks,
bolt rows and the edge of a bucket passing the window.

They are drawn on the background before the particles (so they are never in the mask) and
teach the network that a line, a bright streak, a round head or a dark steel edge is not a
wood chip or a paper scrap. Everything is drawn in float32 RGB 0..255, in place.
"""
from __future__ import annotations

import cv2
import numpy as np

from afrlift.validation import is_number, require

DISTRACTOR_KINDS = ("seam", "dust_streak", "bolts", "bucket_edge")


def _grey(rng: np.random.Generator, lo: float, hi: float) -> tuple[float, float, float]:
    v = float(rng.uniform(lo, hi))
    return (v, v * float(rng.uniform(0.97, 1.03)), v * float(rng.uniform(0.95, 1.05)))


def _seam(img: np.ndarray, rng: np.random.Generator) -> None:
    """A straight joint or weld across the frame: a dark line with a light edge beside it."""
    h, w = img.shape[:2]
    vertical = rng.random() < 0.5
    pos = rng.uniform(0.05, 0.95) * (w if vertical else h)
    tilt = rng.uniform(-0.05, 0.05) * (h if vertical else w)
    thick = int(rng.integers(1, 3))
    if vertical:
        p0, p1 = (int(pos), 0), (int(pos + tilt), h - 1)
        off = (thick + 1, 0)
    else:
        p0, p1 = (0, int(pos)), (w - 1, int(pos + tilt))
        off = (0, thick + 1)
    cv2.line(img, p0, p1, _grey(rng, 10, 60), thick, cv2.LINE_AA)
    cv2.line(img, (p0[0] + off[0], p0[1] + off[1]), (p1[0] + off[0], p1[1] + off[1]),
             _grey(rng, 150, 230), 1, cv2.LINE_AA)


def _dust_streak(img: np.ndarray, rng: np.random.Generator) -> None:
    """A pale, soft vertical run of dust or water down the casing."""
    h, w = img.shape[:2]
    layer = np.zeros((h, w), np.float32)
    x = int(rng.uniform(0, w))
    y0, y1 = sorted(int(v) for v in rng.uniform(0, h, 2))
    cv2.line(layer, (x, y0), (x + int(rng.uniform(-3, 3)), max(y1, y0 + h // 6)), 1.0,
             int(rng.integers(2, 6)), cv2.LINE_AA)
    layer = cv2.GaussianBlur(layer, (0, 0), rng.uniform(1.0, 3.0)) * rng.uniform(0.3, 0.7)
    colour = np.asarray(_grey(rng, 160, 230), np.float32)
    img[:] = img * (1 - layer[..., None]) + colour * layer[..., None]


def _bolts(img: np.ndarray, rng: np.random.Generator) -> None:
    """A row of round bolt heads with a highlight."""
    h, w = img.shape[:2]
    r = max(1, int(round(min(h, w) * rng.uniform(0.01, 0.025))))
    y = int(rng.uniform(0.05, 0.95) * h)
    step = max(4 * r, int(w * rng.uniform(0.12, 0.3)))
    dark, light = _grey(rng, 15, 70), _grey(rng, 150, 230)
    for x in range(int(rng.uniform(0, step)), w, step):
        cv2.circle(img, (x, y), r, dark, -1, cv2.LINE_AA)
        if r >= 2:
            cv2.circle(img, (x - r // 3, y - r // 3), max(1, r // 3), light, -1, cv2.LINE_AA)


def _bucket_edge(img: np.ndarray, rng: np.random.Generator) -> None:
    """The steel edge of a bucket reaching into the frame from one side: a dark plate with a
    bright rim."""
    h, w = img.shape[:2]
    side = int(rng.integers(4))
    depth = rng.uniform(0.05, 0.2)
    a, b = sorted(rng.uniform(0, 1, 2))
    b = max(b, a + 0.3)
    if side == 0:      # top
        pts = [(a * w, 0), (b * w, 0), (b * w, depth * h * rng.uniform(0.6, 1.4)), (a * w, depth * h)]
    elif side == 1:    # bottom
        pts = [(a * w, h), (b * w, h), (b * w, h - depth * h), (a * w, h - depth * h * rng.uniform(0.6, 1.4))]
    elif side == 2:    # left
        pts = [(0, a * h), (0, b * h), (depth * w, b * h), (depth * w * rng.uniform(0.6, 1.4), a * h)]
    else:              # right
        pts = [(w, a * h), (w, b * h), (w - depth * w, b * h), (w - depth * w * rng.uniform(0.6, 1.4), a * h)]
    poly = np.round(np.array(pts)).astype(np.int32)
    cv2.fillPoly(img, [poly], _grey(rng, 25, 110), cv2.LINE_AA)
    cv2.polylines(img, [poly], True, _grey(rng, 160, 240), int(rng.integers(1, 3)), cv2.LINE_AA)


_DRAW = {"seam": _seam, "dust_streak": _dust_streak, "bolts": _bolts, "bucket_edge": _bucket_edge}


def draw_distractors(img: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """Draw ``n`` distractors of random kinds on ``img`` (float32 RGB (H, W, 3), in place);
    returns ``img``."""
    require(is_number(n, 0, None, integer=True), "", "n", n, ">= 0 distractors", sentence=True)
    for kind in rng.choice(DISTRACTOR_KINDS, size=n):
        _DRAW[str(kind)](img, rng)
    return img
