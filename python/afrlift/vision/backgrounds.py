"""Procedural casing backgrounds: what the camera sees behind the particles through the window.

Each family is a different look of the elevator's inside wall behind the plexiglass:
``steel`` (light galvanised sheet, brushed streaks, bolt rows), ``dark_steel`` (the same in
shadow, dusty), ``stained`` (steel under blotches of grime, oil and paint of any hue, with
drips), ``concrete`` (grey to beige cement render with aggregate speckle and pores: what
builds up on a cement plant's casing), ``dusty`` (a surface of any colour under a layer of
dust, thicker in streaks and at the bottom), ``noise`` (procedural multi-scale noise of one or
two random hues at random contrast, from near-uniform colour to busy texture),
``painted`` (coloured paint with wear down to the steel), ``rusty`` (brown-orange corrosion
patches). The coloured training families (stained, dusty, noise) take 40 % of their colours
from the hues of wood (hard negatives: casing that looks like the material). Training uses the first six (many families, any hue, many textures: domain
randomisation); the shifted test set uses painted and rusty, textures it has never seen.
Output: float32 RGB (H, W, 3) in 0..255.
"""
from __future__ import annotations

import cv2
import numpy as np

from afrlift.validation import require_choice
from afrlift.vision.frame_style import BACKGROUND_FAMILIES


def _noise(rng: np.random.Generator, h: int, w: int, cells: int) -> np.ndarray:
    """Smooth noise in about [-1, 1] with ``cells`` features across the width."""
    ch = max(2, int(round(cells * h / w)))
    coarse = rng.uniform(-1, 1, (ch + 2, cells + 2)).astype(np.float32)
    return cv2.resize(coarse, (w, h), interpolation=cv2.INTER_CUBIC)


def _streaks(rng: np.random.Generator, h: int, w: int, vertical: bool) -> np.ndarray:
    """Brushed-metal streaks: white noise smeared along one axis."""
    n = rng.normal(0, 1, (h, w)).astype(np.float32)
    k = max(3, (h if vertical else w) // 4) | 1
    ksize = (1, k) if vertical else (k, 1)
    return cv2.blur(n, ksize) * np.sqrt(k)


def _bolts(img: np.ndarray, rng: np.random.Generator, shade: float) -> None:
    h, w = img.shape[:2]
    if rng.random() < 0.5:
        return
    r = max(1, int(round(min(h, w) * rng.uniform(0.01, 0.02))))
    y = int(rng.uniform(0.05, 0.95) * h)
    step = max(4 * r, int(w * rng.uniform(0.12, 0.25)))
    for x in range(int(rng.uniform(0, step)), w, step):
        cv2.circle(img, (x, y), r, (shade, shade, shade), -1, cv2.LINE_AA)


# hues of wood (orange to brown) on OpenCV's 0..180 scale: casing of the material's colour is
# where a segmenter fails (rust, brown dust, primer), so the coloured families draw a share of
# their colours from this band as hard negatives
MATERIAL_HUES = (5.0, 25.0)
MATERIAL_LIKE_SHARE = 0.4


def _hsv_colour(rng: np.random.Generator, sat: tuple[float, float], val: tuple[float, float],
                material_like: float = MATERIAL_LIKE_SHARE) -> np.ndarray:
    """An RGB colour (3,) float32: with probability ``material_like`` of a wood hue (and
    saturated), else of a uniformly random hue."""
    if rng.random() < material_like:
        hsv = np.array([[[rng.uniform(*MATERIAL_HUES), rng.uniform(max(sat[0], 80), max(sat[1], 200)),
                          rng.uniform(*val)]]], np.uint8)
    else:
        hsv = np.array([[[rng.uniform(0, 180), rng.uniform(*sat), rng.uniform(*val)]]], np.uint8)
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0].astype(np.float32)


def _octaves(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    """Multi-scale noise in about [-1, 1]: a random mix of 2..40 features across the width."""
    out = np.zeros((h, w), np.float32)
    total = 0.0
    for cells in (2, 5, 12, 40):
        a = rng.uniform(0.0, 1.0)
        out += a * _noise(rng, h, w, cells)
        total += a
    return out / max(total, 1e-6)


def casing_background(family: str, seed: int, height: int, width: int) -> np.ndarray:
    """A background of ``family`` (see the module docstring), deterministic in ``seed``."""
    require_choice("", "family", family, BACKGROUND_FAMILIES)
    rng = np.random.default_rng(seed)
    h, w = height, width
    big = _noise(rng, h, w, 3)
    mid = _noise(rng, h, w, 9)
    if family in ("steel", "dark_steel"):
        level = rng.uniform(95, 150) if family == "steel" else rng.uniform(35, 75)
        base = np.array([level, level * rng.uniform(1.0, 1.04), level * rng.uniform(1.0, 1.08)], np.float32)
        field = 1 + 0.10 * big + 0.05 * mid + 0.04 * _streaks(rng, h, w, rng.random() < 0.5)
        img = base[None, None] * field[..., None]
        if family == "dark_steel":  # dust: lighter, grainy patches
            dust = np.clip(_noise(rng, h, w, 6), 0, 1) * rng.uniform(10, 25)
            img += dust[..., None]
    elif family == "painted":
        hue = rng.uniform(0, 180)
        hsv = np.array([[[hue, rng.uniform(80, 180), rng.uniform(70, 160)]]], np.uint8)
        base = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0].astype(np.float32)
        wear = np.clip(_noise(rng, h, w, 7) - 0.4, 0, 1)[..., None] * 1.6
        steel = np.full(3, rng.uniform(90, 140), np.float32)
        img = base * (1 + 0.08 * big[..., None]) * (1 - wear) + steel * wear
    elif family == "stained":
        level = rng.uniform(45, 140)
        img = np.full((h, w, 3), level, np.float32) * (1 + 0.08 * big + 0.04 * _streaks(rng, h, w, True))[..., None]
        for _ in range(int(rng.integers(1, 4))):   # blotches, each of its own hue
            colour = _hsv_colour(rng, (40, 200), (50, 200))
            cover = np.clip(_noise(rng, h, w, int(rng.integers(3, 9))) * 1.5 + rng.uniform(-0.6, 0.4), 0, 1)
            if rng.random() < 0.5:                 # drips run down
                cover = cv2.blur(cover, (1, max(3, h // 6) | 1))
            cover = (cover * rng.uniform(0.5, 1.0))[..., None]
            img = img * (1 - cover) + colour * cover * (1 + 0.1 * mid[..., None])
    elif family == "concrete":
        level = rng.uniform(80, 170)
        warm = rng.uniform(0.0, 0.12)                           # grey to beige
        base = np.array([level * (1 + warm), level * (1 + warm / 2), level * (1 - warm)], np.float32)
        speckle = cv2.GaussianBlur(rng.normal(0, 1, (h, w)).astype(np.float32), (0, 0), rng.uniform(0.4, 1.2))
        pores = (rng.random((h, w)) < rng.uniform(0.002, 0.01)).astype(np.float32)
        pores = cv2.dilate(pores, np.ones((2, 2), np.uint8)) * rng.uniform(0.3, 0.6)
        field = 1 + 0.12 * big + 0.06 * mid + rng.uniform(0.04, 0.12) * speckle - pores
        img = base[None, None] * field[..., None]
    elif family == "dusty":
        under = _hsv_colour(rng, (0, 200), (40, 170))
        img = under[None, None] * (1 + 0.1 * big + 0.05 * _streaks(rng, h, w, True))[..., None]
        dust_colour = np.array([rng.uniform(150, 210)] * 3, np.float32) * np.array([1.0, 0.97, 0.9], np.float32)
        cover = rng.uniform(0.3, 0.8) + 0.3 * _noise(rng, h, w, int(rng.integers(3, 10)))
        cover = cover + rng.uniform(0.0, 0.4) * (np.arange(h, dtype=np.float32)[:, None] / h)  # settles low
        streak = cv2.blur(rng.random((h, w)).astype(np.float32), (1, max(3, h // 3) | 1))
        cover = np.clip(cover + rng.uniform(0.0, 0.6) * (streak - 0.5), 0, 0.95)[..., None]
        img = img * (1 - cover) + dust_colour * cover * (1 + 0.05 * mid[..., None])
    elif family == "noise":
        a, b = _hsv_colour(rng, (0, 230), (30, 200)), _hsv_colour(rng, (0, 230), (30, 200))
        if rng.random() < 0.5:                                  # one hue, shades of it
            b = a * rng.uniform(0.6, 1.4)
        t = np.clip(0.5 + rng.uniform(0.2, 1.5) * _octaves(rng, h, w), 0, 1)[..., None]
        img = a * (1 - t) + b * t
        img = img * (1 + rng.uniform(0.0, 0.15) * _streaks(rng, h, w, rng.random() < 0.5))[..., None]
    else:  # rusty
        level = rng.uniform(60, 120)
        steel = np.array([level, level, level * 1.03], np.float32)
        rust = np.clip(_noise(rng, h, w, 5) + 0.3 * mid + rng.uniform(-0.2, 0.4), 0, 1)[..., None]
        colour = np.array([rng.uniform(120, 170), rng.uniform(55, 85), rng.uniform(20, 45)], np.float32)
        img = steel * (1 - rust) + colour * rust * (1 + 0.15 * mid[..., None])
    _bolts(img, rng, float(rng.uniform(20, 60)))
    return np.clip(img, 0, 255).astype(np.float32)
