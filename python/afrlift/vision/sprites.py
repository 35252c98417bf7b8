"""Algorithm 1 of the article: background separation of single-particle photos into sprites.

One photo shows one particle on a plain background. The steps are exactly the article's list:

1. detect the background by its pixel range (HSV ``inRange``);
2. extract the particle with a bitwise "and" (background turned black);
3. keep a copy of the extracted particle (its colours become the sprite);
4. grey + blur of the extracted image;
5. inverse binary threshold: the (black) background becomes 255, the particle 0; its complement
   is the particle mask;
6. morphology: opening (removes specks the HSV range let through), then closing (fills holes,
   e.g. dark grain lines below the threshold); optionally only the largest component is kept,
   because a photo holds one particle;
7. distance transform of the mask: the "sure foreground" is what lies at least ``edge_trim`` px
   inside the outline (the outermost pixels are blends with the background colour);
8. the alpha channel of the sprite and of its contour (mask) is set from the sure foreground,
   ramped over ``feather`` px so that a resized sprite keeps an anti-aliased edge.

Images here are numpy uint8 arrays in RGB(A) order, shape (H, W, 3|4); masks are bool (H, W).
"""
from __future__ import annotations

import os
import pathlib
from dataclasses import dataclass

import cv2
import numpy as np

from afrlift.validation import require, require_number

PHOTO_SUFFIXES = (".png", ".jpg", ".jpeg")


@dataclass(frozen=True)
class SeparationParams:
    """Parameters of Algorithm 1.

    ``background_hsv_low``/``_high``: inclusive OpenCV HSV range of the background
    (H in 0..179, S and V in 0..255). The default is a plain blue backdrop, which neither wood
    (hue ~10-25) nor paper (low saturation) falls into.
    ``blur_ksize``: odd Gaussian kernel [px] of step 4. ``threshold``: grey level (0..254) of
    the inverse binary threshold (step 5). ``morph_ksize``/``morph_iterations``: elliptic kernel
    [px] and repeats of opening and closing (step 6). ``edge_trim`` [px]: distance inside the
    outline where the sure foreground starts; ``feather`` [px]: alpha ramp width (steps 7-8).
    ``pad`` [px]: transparent border kept around the cropped sprite.
    """

    background_hsv_low: tuple[int, int, int] = (95, 70, 30)
    background_hsv_high: tuple[int, int, int] = (135, 255, 255)
    blur_ksize: int = 5
    threshold: int = 8
    morph_ksize: int = 5
    morph_iterations: int = 1
    keep_largest: bool = True
    edge_trim: float = 0.5
    feather: float = 1.5
    pad: int = 2

    def __post_init__(self) -> None:
        for name, hi in (("background_hsv_low", (179, 255, 255)), ("background_hsv_high", (179, 255, 255))):
            v = getattr(self, name)
            require(len(v) == 3, "SeparationParams", name, v, "3 values (H, S, V)", sentence=True)
            for k, (c, h) in enumerate(zip(v, hi)):
                require_number("SeparationParams", f"{name}[{k}]", c, 0, h, integer=True)
        for k in range(3):
            if self.background_hsv_low[k] > self.background_hsv_high[k]:
                raise ValueError(f"SeparationParams.background_hsv_low[{k}]="
                                 f"{self.background_hsv_low[k]} exceeds background_hsv_high[{k}]="
                                 f"{self.background_hsv_high[k]}")
        require_number("SeparationParams", "blur_ksize", self.blur_ksize, 1, 31, integer=True)
        require(self.blur_ksize % 2 == 1, "SeparationParams", "blur_ksize", self.blur_ksize, "odd", sentence=True)
        require_number("SeparationParams", "threshold", self.threshold, 0, 254, integer=True)
        require_number("SeparationParams", "morph_ksize", self.morph_ksize, 1, 31, integer=True)
        require_number("SeparationParams", "morph_iterations", self.morph_iterations, 0, 10, integer=True)
        require_number("SeparationParams", "edge_trim", self.edge_trim, 0.0, 20.0)
        require_number("SeparationParams", "feather", self.feather, 0.0, 20.0)
        require_number("SeparationParams", "pad", self.pad, 0, 64, integer=True)

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class Sprite:
    """A background-separated particle: ``rgba`` uint8 (h, w, 4), RGB order, alpha 0..255;
    ``mask`` bool (h, w), the particle's contour filled (alpha >= 128 where the sprite came from
    Algorithm 1). ``origin``: (row, col) of the sprite's top-left pixel in the photo it was cut
    from. ``area`` is the mask area in pixels (used to scale the sprite to a true size)."""

    rgba: np.ndarray
    mask: np.ndarray
    origin: tuple[int, int] = (0, 0)

    def __post_init__(self) -> None:
        if self.rgba.ndim != 3 or self.rgba.shape[2] != 4 or self.rgba.dtype != np.uint8:
            raise ValueError(f"Sprite.rgba must be uint8 (h, w, 4), got {self.rgba.dtype} {self.rgba.shape}")
        if self.mask.shape != self.rgba.shape[:2]:
            raise ValueError(f"Sprite.mask must have shape {self.rgba.shape[:2]}, got {self.mask.shape}")
        object.__setattr__(self, "mask", np.asarray(self.mask, dtype=bool))
        if not self.mask.any():
            raise ValueError("Sprite.mask is empty: no particle pixels")

    @property
    def area(self) -> int:
        return int(self.mask.sum())

    def mask_in(self, shape: tuple[int, int]) -> np.ndarray:
        """The mask placed back into an image of ``shape`` (the photo it was cut from)."""
        out = np.zeros(shape, bool)
        r, c = self.origin
        h, w = self.mask.shape
        out[r:r + h, c:c + w] = self.mask[:max(0, shape[0] - r), :max(0, shape[1] - c)]
        return out


class PhotoError(ValueError):
    """A photo that cannot be read or holds no particle."""


def separate_background(photo_rgb: np.ndarray, params: SeparationParams = SeparationParams()) -> Sprite:
    """Algorithm 1 on one photo (uint8 RGB, shape (H, W, 3)) -> the cropped :class:`Sprite`.

    Raises :class:`PhotoError` when no particle is left after the separation."""
    photo_rgb = np.asarray(photo_rgb)
    if photo_rgb.ndim != 3 or photo_rgb.shape[2] != 3 or photo_rgb.dtype != np.uint8:
        raise ValueError(f"photo_rgb must be uint8 (H, W, 3), got {photo_rgb.dtype} {photo_rgb.shape}")
    p = params
    # 1. background by its HSV range
    hsv = cv2.cvtColor(photo_rgb, cv2.COLOR_RGB2HSV)
    background = cv2.inRange(hsv, np.array(p.background_hsv_low, np.uint8),
                             np.array(p.background_hsv_high, np.uint8))
    # 2. extract the particle: bitwise and with the not-background region
    extracted = cv2.bitwise_and(photo_rgb, photo_rgb, mask=cv2.bitwise_not(background))
    # 3. the copy whose colours the sprite keeps
    particle = extracted.copy()
    # 4. grey + blur
    grey = cv2.GaussianBlur(cv2.cvtColor(extracted, cv2.COLOR_RGB2GRAY), (p.blur_ksize, p.blur_ksize), 0)
    # 5. inverse binary threshold: background (black) -> 255; the particle mask is the rest
    _, inv = cv2.threshold(grey, p.threshold, 255, cv2.THRESH_BINARY_INV)
    mask = cv2.bitwise_not(inv)
    # 6. morphology: open removes specks, close fills holes in the particle
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (p.morph_ksize, p.morph_ksize))
    if p.morph_iterations:
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel, iterations=p.morph_iterations)
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, kernel, iterations=p.morph_iterations)
    if p.keep_largest:
        mask = _largest_component(mask)
    if not mask.any():
        raise PhotoError("no particle found: every pixel is background after Algorithm 1 "
                         f"(background HSV range {p.background_hsv_low}..{p.background_hsv_high})")
    # 7. sure foreground from the distance transform (distance to the nearest background pixel)
    dist = cv2.distanceTransform(mask, cv2.DIST_L2, 5)
    # 8. alpha of the particle and of its contour from the sure foreground, with a soft ramp
    if p.feather > 0:
        alpha = np.clip((dist - p.edge_trim) / p.feather, 0.0, 1.0)
    else:
        alpha = (dist > p.edge_trim).astype(np.float32)
    alpha8 = np.round(alpha * 255).astype(np.uint8)
    contour = alpha8 >= 128
    if not contour.any():
        raise PhotoError(f"particle is thinner than edge_trim + feather/2 = "
                         f"{p.edge_trim + p.feather / 2} px; nothing is sure foreground")
    rgba = np.dstack([particle, alpha8])
    return _crop(Sprite(rgba=rgba, mask=contour), p.pad)


def _largest_component(mask: np.ndarray) -> np.ndarray:
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n <= 2:
        return mask
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    return np.where(labels == best, 255, 0).astype(np.uint8)


def _crop(sprite: Sprite, pad: int) -> Sprite:
    ys, xs = np.nonzero(sprite.rgba[..., 3])
    r0, r1 = max(ys.min() - pad, 0), min(ys.max() + 1 + pad, sprite.rgba.shape[0])
    c0, c1 = max(xs.min() - pad, 0), min(xs.max() + 1 + pad, sprite.rgba.shape[1])
    return Sprite(rgba=np.ascontiguousarray(sprite.rgba[r0:r1, c0:c1]),
                  mask=np.ascontiguousarray(sprite.mask[r0:r1, c0:c1]), origin=(int(r0), int(c0)))


def estimate_background_range(photo_rgb: np.ndarray, border: int = 8,
                              margin: tuple[int, int, int] = (8, 40, 40)) -> tuple[tuple[int, int, int], tuple[int, int, int]]:
    """Guess the HSV background range of a photo from its border (the particle must not touch
    it): the 1st..99th percentile of the border pixels widened by ``margin``. Returns (low, high)
    for :class:`SeparationParams`. Hue wrap-around (red backdrops) is not handled."""
    photo_rgb = np.asarray(photo_rgb)
    require_number("", "border", border, 1, min(photo_rgb.shape[:2]) // 2, integer=True)
    hsv = cv2.cvtColor(photo_rgb, cv2.COLOR_RGB2HSV)
    ring = np.concatenate([hsv[:border].reshape(-1, 3), hsv[-border:].reshape(-1, 3),
                           hsv[:, :border].reshape(-1, 3), hsv[:, -border:].reshape(-1, 3)])
    lo = np.percentile(ring, 1, axis=0) - np.asarray(margin)
    hi = np.percentile(ring, 99, axis=0) + np.asarray(margin)
    top = np.array([179, 255, 255])
    lo = np.clip(np.floor(lo), 0, top).astype(int)
    hi = np.clip(np.ceil(hi), 0, top).astype(int)
    return tuple(int(v) for v in lo), tuple(int(v) for v in hi)


def read_photo(path: str | os.PathLike) -> np.ndarray:
    """Read a PNG/JPG photo as uint8 RGB (H, W, 3); raises :class:`PhotoError` naming the file."""
    path = pathlib.Path(path)
    if path.suffix.lower() not in PHOTO_SUFFIXES:
        raise PhotoError(f"photo {str(path)!r} has suffix {path.suffix!r}; allowed: {PHOTO_SUFFIXES}")
    if not path.is_file():
        raise PhotoError(f"photo {str(path)!r} does not exist")
    data = np.fromfile(path, dtype=np.uint8)
    img = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if img is None:
        raise PhotoError(f"photo {str(path)!r} is not a readable PNG/JPG image")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def sprites_from_folder(folder: str | os.PathLike, params: SeparationParams | None = None,
                        *, auto_background: bool = False) -> list[Sprite]:
    """Algorithm 1 on every PNG/JPG photo of ``folder`` (sorted by name).

    ``params`` defaults to :class:`SeparationParams` (a blue backdrop); with
    ``auto_background`` the HSV range is estimated per photo from its border instead.
    Raises :class:`PhotoError` listing every file that could not be read or separated."""
    folder = pathlib.Path(folder)
    if not folder.is_dir():
        raise PhotoError(f"photo folder {str(folder)!r} does not exist or is not a folder")
    files = sorted(f for f in folder.iterdir() if f.suffix.lower() in PHOTO_SUFFIXES)
    if not files:
        raise PhotoError(f"photo folder {str(folder)!r} holds no {PHOTO_SUFFIXES} files")
    params = params or SeparationParams()
    sprites, errors = [], []
    for f in files:
        try:
            photo = read_photo(f)
            p = params
            if auto_background:
                lo, hi = estimate_background_range(photo)
                p = SeparationParams(**{**params.__dict__, "background_hsv_low": lo,
                                        "background_hsv_high": hi})
            sprites.append(separate_background(photo, p))
        except PhotoError as exc:
            errors.append(f"{f.name}: {exc}")
    if errors:
        raise PhotoError(f"{len(errors)} of {len(files)} photos in {str(folder)!r} failed:\n  "
                         + "\n  ".join(errors))
    return sprites
