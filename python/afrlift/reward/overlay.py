"""Draw the reward window (green) and its red region on an image (the article's Figs. 11, 24, 26)."""
from __future__ import annotations

import numpy as np

from afrlift.reward.window import PixelBox, RewardRegions

GREEN = (0, 200, 0)
RED = (220, 0, 0)


def _outline(img: np.ndarray, box: PixelBox, colour, thickness: int) -> None:
    h, w = img.shape[:2]
    r0, r1 = max(0, box.r0), min(h, box.r1)
    c0, c1 = max(0, box.c0), min(w, box.c1)
    if r1 <= r0 or c1 <= c0:
        return
    t = max(1, min(thickness, (r1 - r0 + 1) // 2, (c1 - c0 + 1) // 2))
    img[r0:r0 + t, c0:c1] = colour
    img[r1 - t:r1, c0:c1] = colour
    img[r0:r1, c0:c0 + t] = colour
    img[r0:r1, c1 - t:c1] = colour


def draw_regions(image: np.ndarray, regions: RewardRegions, thickness: int = 2,
                 mask: np.ndarray | None = None) -> np.ndarray:
    """A copy of ``image`` (H, W, 3) uint8 or (H, W) grey/bool, as uint8 RGB, with the reward
    window outlined green and the red region outlined red; ``mask`` (H, W) bool, if given, is
    tinted white on top (the detected material)."""
    img = np.asarray(image)
    if img.shape[:2] != (regions.height, regions.width):
        raise ValueError(f"image shape {img.shape[:2]} does not match the regions' image "
                         f"({regions.height}, {regions.width})")
    if img.ndim == 2:
        g = img.astype(float)
        if img.dtype == bool or g.max(initial=0) <= 1.0:
            g = g * 255.0
        img = np.repeat(g[..., None], 3, axis=2)
    elif img.ndim != 3 or img.shape[2] not in (3, 4):
        raise ValueError(f"image must have shape (H, W) or (H, W, 3), got {img.shape}")
    out = np.clip(np.asarray(img[..., :3], dtype=float), 0, 255).astype(np.uint8).copy()
    if mask is not None:
        m = np.asarray(mask, dtype=bool)
        out[m] = (0.5 * out[m] + 127.5).astype(np.uint8)
    _outline(out, regions.window, GREEN, thickness)
    _outline(out, regions.red, RED, thickness)
    return out
