"""Procedural casing backgrounds: what the camera sees behind the particles through the window.

Each family is a different look of the elevator's inside wall behind the plexiglass:
``steel`` (light galvanised sheet, brushed streaks, bolt rows), ``dark_steel`` (the same in
shadow, dusty), ``painted`` (coloured paint with wear), ``rusty`` (brown-orange corrosion
patches), ``stained`` (steel under blotches of grime, oil and paint of any hue, with
drips: colour variety for training that is neither the painted nor the rusty texture).
Training uses steel and dark steel (and stained where asked), the shifted test set painted
and rusty.
Output: float32 RGB (H, W, 3) in 0..255.
"""
from __future__ import annotations

import cv2
import numpy as np

from afrlift.vision._checks import check_choice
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


def casing_background(family: str, seed: int, height: int, width: int) -> np.ndarray:
    """A background of ``family`` (see the module docstring), deterministic in ``seed``."""
    check_choice("family", family, BACKGROUND_FAMILIES)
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
            hsv = np.array([[[rng.uniform(0, 180), rng.uniform(40, 200), rng.uniform(50, 200)]]], np.uint8)
            colour = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0].astype(np.float32)
            cover = np.clip(_noise(rng, h, w, int(rng.integers(3, 9))) * 1.5 + rng.uniform(-0.6, 0.4), 0, 1)
            if rng.random() < 0.5:                 # drips run down
                cover = cv2.blur(cover, (1, max(3, h // 6) | 1))
            cover = (cover * rng.uniform(0.5, 1.0))[..., None]
            img = img * (1 - cover) + colour * cover * (1 + 0.1 * mid[..., None])
    else:  # rusty
        level = rng.uniform(60, 120)
        steel = np.array([level, level, level * 1.03], np.float32)
        rust = np.clip(_noise(rng, h, w, 5) + 0.3 * mid + rng.uniform(-0.2, 0.4), 0, 1)[..., None]
        colour = np.array([rng.uniform(120, 170), rng.uniform(55, 85), rng.uniform(20, 45)], np.float32)
        img = steel * (1 - rust) + colour * rust * (1 + 0.15 * mid[..., None])
    _bolts(img, rng, float(rng.uniform(20, 60)))
    return np.clip(img, 0, 255).astype(np.float32)
