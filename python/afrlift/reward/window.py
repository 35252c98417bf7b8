"""The reward window and its red (fall-back) region in image pixels, from the scene geometry.

Both rectangles are defined in scene metres by the elevator stage (``WindowGeometry.reward_window``
and ``WindowGeometry.fallback_region``, (x0, x1, z0, z1)) and projected through the window camera;
nothing here is a hand-placed pixel box. The red region is clipped to the reward window, since
Eq. (1) only counts material inside the window.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afrlift.vision.camera import WindowCamera


@dataclass(frozen=True)
class PixelBox:
    """Half-open pixel rectangle: ``image[r0:r1, c0:c1]``."""

    c0: int
    c1: int
    r0: int
    r1: int

    @property
    def area(self) -> int:
        """Pixels in the box."""
        return max(0, self.c1 - self.c0) * max(0, self.r1 - self.r0)

    @property
    def slices(self) -> tuple[slice, slice]:
        """(rows, cols) slices for numpy indexing."""
        return slice(self.r0, self.r1), slice(self.c0, self.c1)

    def intersect(self, other: "PixelBox") -> "PixelBox":
        c0, r0 = max(self.c0, other.c0), max(self.r0, other.r0)
        return PixelBox(c0, max(c0, min(self.c1, other.c1)), r0, max(r0, min(self.r1, other.r1)))

    def to_mask(self, height: int, width: int) -> np.ndarray:
        """Boolean image (height, width), True inside the box."""
        m = np.zeros((height, width), dtype=bool)
        m[self.slices] = True
        return m


@dataclass(frozen=True)
class RewardRegions:
    """The reward window and the red region (inside it) of one image size, in pixels."""

    window: PixelBox
    red: PixelBox
    width: int
    height: int


def reduce_mask(mask: np.ndarray, k: int) -> np.ndarray:
    """A bool mask (H, W) reduced by ``k`` on each axis to (ceil(H/k), ceil(W/k)): a reduced
    pixel is True where at least half of its k x k block is (blocks past the edge count the
    missing pixels as False)."""
    h, w = mask.shape
    hp, wp = -(-h // k), -(-w // k)
    padded = np.zeros((hp * k, wp * k), dtype=np.uint16)
    padded[:h, :w] = mask
    counts = padded.reshape(hp, k, wp, k).sum(axis=(1, 3))
    return 2 * counts >= k * k


def reduce_regions(regions: RewardRegions, k: int) -> RewardRegions:
    """The regions of the image reduced by :func:`reduce_mask`: a reduced pixel is in a box
    where any pixel of its block is."""
    def box(b: PixelBox) -> PixelBox:
        return PixelBox(b.c0 // k, -(-b.c1 // k), b.r0 // k, -(-b.r1 // k))
    return RewardRegions(window=box(regions.window), red=box(regions.red),
                         width=-(-regions.width // k), height=-(-regions.height // k))


def reward_regions(camera: WindowCamera) -> RewardRegions:
    """Project the scene's reward window and fall-back region into the camera's image.

    Raises ValueError when either rectangle covers no pixel of the image (the geometry and the
    camera disagree), naming the rectangle and its extent in metres and in pixels.
    """
    g = camera.geometry
    window = PixelBox(*camera.region_to_pixels(g.reward_window))
    if window.area == 0:
        raise ValueError(f"reward_window {g.reward_window} m covers no pixel of the "
                         f"{camera.width} x {camera.height} px window image (pixels {window}); "
                         f"it must overlap the plexiglass window x {g.x_min}..{g.x_max}, "
                         f"z {g.z_min}..{g.z_max} m")
    red = PixelBox(*camera.region_to_pixels(g.fallback_region)).intersect(window)
    if red.area == 0:
        raise ValueError(f"fallback_region {g.fallback_region} m covers no pixel of the reward "
                         f"window {g.reward_window} m at {camera.width} x {camera.height} px")
    return RewardRegions(window=window, red=red, width=camera.width, height=camera.height)


def regions_for_mask(geometry, mask_shape: tuple[int, int]) -> RewardRegions:
    """:func:`reward_regions` for the camera that made masks of shape (H, W)."""
    h, w = int(mask_shape[0]), int(mask_shape[1])
    return reward_regions(WindowCamera(geometry=geometry, width=w, height=h))
