"""Helpers of the vision tests (imported by test modules; fixtures live in conftest.py)."""
from __future__ import annotations

import numpy as np

from afrlift.elevator.frames import WindowFrame
from afrlift.vision.sprites import Sprite


def disc_sprite(colour: tuple[int, int, int], radius: int = 20) -> Sprite:
    """A uniformly coloured, hard-edged disc sprite of ``radius`` px."""
    size = 2 * radius + 5
    yy, xx = np.mgrid[0:size, 0:size]
    inside = (yy - size // 2) ** 2 + (xx - size // 2) ** 2 <= radius ** 2
    rgba = np.zeros((size, size, 4), np.uint8)
    rgba[inside, :3] = colour
    rgba[inside, 3] = 255
    return Sprite(rgba=rgba, mask=inside)


def make_frame(u, w, depth, radius, vu=None, vw=None, material="wood") -> WindowFrame:
    n = len(u)
    return WindowFrame(u=np.asarray(u, float), w=np.asarray(w, float), depth=np.asarray(depth, float),
                       radius=np.asarray(radius, float),
                       vu=np.zeros(n) if vu is None else np.asarray(vu, float),
                       vw=np.zeros(n) if vw is None else np.asarray(vw, float),
                       material=material, bucket=0, phase=0.5, time=0.0)
