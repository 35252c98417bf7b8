"""Orthographic camera of the plexiglass window: scene metres to image pixels.

The window rectangle (x_min..x_max, z_min..z_max) fills the whole image; columns run with x
(toward the chute), rows run down from z_max (image row 0 is the top of the window).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afrlift.elevator.frames import WindowGeometry
from afrlift.validation import is_number, require


@dataclass(frozen=True)
class WindowCamera:
    """Maps scene (x, z) in metres to (col, row) in pixels for an image of width × height."""

    geometry: WindowGeometry
    width: int
    height: int

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            v = getattr(self, name)
            require(is_number(v, 8, None, integer=True), "WindowCamera", name, v, "an integer >= 8 pixels",
                    sentence=True)
        if self.geometry.width <= 0 or self.geometry.height <= 0:
            raise ValueError(f"window must have positive size, got {self.geometry.width} x "
                             f"{self.geometry.height} m")

    @property
    def px_per_m(self) -> tuple[float, float]:
        """Pixels per metre along columns and rows."""
        return self.width / self.geometry.width, self.height / self.geometry.height

    def to_pixels(self, x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Scene (x, z) [m] to continuous pixel coordinates (col, row)."""
        sx, sz = self.px_per_m
        col = (np.asarray(x, dtype=float) - self.geometry.x_min) * sx
        row = (self.geometry.z_max - np.asarray(z, dtype=float)) * sz
        return col, row

    def window_to_pixels(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Window (u, w) [m, from the lower-left corner] to pixel coordinates (col, row)."""
        return self.to_pixels(np.asarray(u, dtype=float) + self.geometry.x_min,
                              np.asarray(w, dtype=float) + self.geometry.z_min)

    def region_to_pixels(self, region: tuple[float, float, float, float]) -> tuple[int, int, int, int]:
        """A scene rectangle (x0, x1, z0, z1) to the pixel slice bounds (c0, c1, r0, r1),
        clipped to the image, such that ``image[r0:r1, c0:c1]`` is the region."""
        x0, x1, z0, z1 = region
        c0, r1 = self.to_pixels(min(x0, x1), min(z0, z1))
        c1, r0 = self.to_pixels(max(x0, x1), max(z0, z1))
        clip = lambda v, hi: int(np.clip(np.round(v), 0, hi))  # noqa: E731
        return clip(c0, self.width), clip(c1, self.width), clip(r0, self.height), clip(r1, self.height)

    def metres_to_pixels(self, length: np.ndarray) -> np.ndarray:
        """A length in metres (a radius) to pixels, using the mean of the two scales."""
        sx, sz = self.px_per_m
        return np.asarray(length, dtype=float) * 0.5 * (sx + sz)
