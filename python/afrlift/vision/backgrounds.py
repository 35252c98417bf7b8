"""Procedural casing backgrounds: what the camera sees behind the particles through the window.

Each family is a different look of the elevator's inside wall behind the plexiglass:
``steel`` (light galvanised sheet, brushed streaks, bolt rows), ``dark_steel`` (the same in
shadow, dusty), ``stained`` (steel under blotches of grime, oil and paint of any hue, with
drips), ``concrete`` (grey to beige cement render with aggregate speckle and pores: what
builds up on a cement plant's casing), ``dusty`` (a surface of any colour under a layer of
dust, thicker in streaks and at the bottom), ``noise`` (procedural multi-scale noise of one or
two random hues at random contrast, from near-uniform colour to busy texture),
``plate`` (sheet of any coating, corrugated in ribs or raised in the lozenges of tread plate:
a regular relief of edges), ``flaking`` (a coating cracked into sharp-edged flakes of two to
four colours, some flaked off to the steel), ``painted`` (coloured paint with wear down to the
steel), ``rusty`` (brown-orange corrosion patches). The coloured training families (stained,
dusty, noise, plate, flaking) take 40 % of their colours from the hues of wood (hard negatives:
casing that looks like the material). Training uses the first eight (many families, any hue,
many textures: domain randomisation); the shifted test set uses painted and rusty, textures it
has never seen.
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


def _plate(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    """Relief shading (about 1 +- 0.3) of corrugated ribs or of tread plate's raised lozenges."""
    if rng.random() < 0.5:                                  # ribs, across or along the frame
        period = rng.uniform(8, 40)
        across = rng.random() < 0.5                         # varies along x (vertical ribs)
        axis = np.arange(w if across else h, dtype=np.float32)
        rib = rng.uniform(0.1, 0.3) * np.sin(2 * np.pi * axis / period + rng.uniform(0, 2 * np.pi))
        return np.broadcast_to(rib[None, :] if across else rib[:, None], (h, w)) + 1.0
    relief = np.zeros((h, w), np.float32)
    step = rng.uniform(12, 30)
    length, width = step * rng.uniform(0.25, 0.35), max(1.0, step * rng.uniform(0.06, 0.1))
    for row, y in enumerate(np.arange(rng.uniform(0, step), h + step, step / 2)):
        for x in np.arange(rng.uniform(0, step) + (step / 2) * (row % 2), w + step, step):
            angle = 45.0 if (row + int(x // step)) % 2 else -45.0
            cv2.ellipse(relief, (int(x), int(y)), (int(length), int(width)), angle, 0, 360, 1.0, -1, cv2.LINE_AA)
    lit = relief - np.roll(relief, 1, axis=0)             # raised: lit above, shadow below
    return 1.0 + 0.08 * relief + rng.uniform(0.15, 0.3) * lit


def _flakes(rng: np.random.Generator, h: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    """Voronoi flakes on a half-resolution grid: each pixel's flake index (H, W) and a crack
    mask (H, W), 1 on the flakes' edges."""
    hh, hw = (h + 1) // 2, (w + 1) // 2
    n = int(rng.integers(15, 90))
    pts = rng.uniform(0, 1, (n, 2)) * (hh, hw)
    yy, xx = np.mgrid[0:hh, 0:hw].astype(np.float32)
    best = np.full((hh, hw), np.inf, np.float32)
    second = best.copy()
    label = np.zeros((hh, hw), np.int32)
    for k, (py, px) in enumerate(pts):
        d = (yy - py) ** 2 + (xx - px) ** 2
        closer = d < best
        second = np.where(closer, best, np.minimum(second, d))
        label = np.where(closer, k, label)
        best = np.minimum(best, d)
    crack = (np.sqrt(second) - np.sqrt(best) < rng.uniform(0.5, 1.2)).astype(np.float32)
    size = (w, h)
    return (cv2.resize(label, size, interpolation=cv2.INTER_NEAREST),
            cv2.resize(crack, size, interpolation=cv2.INTER_LINEAR))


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
    elif family == "plate":
        base = (np.full(3, rng.uniform(80, 160), np.float32) if rng.random() < 0.5
                else _hsv_colour(rng, (20, 160), (60, 170)))
        img = base[None, None] * (_plate(rng, h, w) * (1 + 0.08 * big + 0.03 * mid))[..., None]
    elif family == "flaking":
        palette = np.stack([_hsv_colour(rng, (30, 200), (50, 190)) for _ in range(int(rng.integers(2, 5)))])
        steel = np.full(3, rng.uniform(80, 140), np.float32)
        label, crack = _flakes(rng, h, w)
        n = int(label.max()) + 1
        colours = palette[rng.integers(0, len(palette), n)] * rng.uniform(0.9, 1.1, (n, 1)).astype(np.float32)
        bare = rng.random(n) < rng.uniform(0.0, 0.35)
        colours[bare] = steel
        img = colours[label] * (1 + 0.06 * big - rng.uniform(0.3, 0.6) * crack)[..., None]
    else:  # rusty
        level = rng.uniform(60, 120)
        steel = np.array([level, level, level * 1.03], np.float32)
        rust = np.clip(_noise(rng, h, w, 5) + 0.3 * mid + rng.uniform(-0.2, 0.4), 0, 1)[..., None]
        colour = np.array([rng.uniform(120, 170), rng.uniform(55, 85), rng.uniform(20, 45)], np.float32)
        img = steel * (1 - rust) + colour * rust * (1 + 0.15 * mid[..., None])
    _bolts(img, rng, float(rng.uniform(20, 60)))
    return np.clip(img, 0, 255).astype(np.float32)
