"""Algorithm 2 of the article: a synthetic camera frame and its ground-truth mask from the
particles in the window.

For each particle of a :class:`~afrlift.elevator.frames.WindowFrame`, far ones first:

1. project its centre to pixels with the orthographic :class:`WindowCamera`;
2. pick a sprite of the frame's material (and one of its 8 flips/quarter turns) and resize it
   to the particle's true size: scaled so that its contour area equals the sphere's projected
   area pi r^2 (in pixels), so the mask's area is what the DEM particle covers;
3. smear it along its in-plane velocity over the exposure time (motion blur, per particle);
4. normalise the alphas and lay it over the canvas ("over" compositing with premultiplied
   colours), and draw its mask at the same place at the same time (alpha >= 0.5 of the very
   alpha that was composited, so image and mask agree pixel for pixel).

Before the particles, the casing background gets the style's distractors (seams, dust
streaks, bolts, a bucket edge: never material, never in the mask). After them, the whole frame
goes through the camera (:mod:`afrlift.vision.camera_effects`: roll and zoom of image and mask,
lighting, colour temperature, vignetting, glare on the window, camera shake, defocus, gamma,
sensor noise, JPEG). Background and distractors are deterministic in the style's
``background_seed``; everything else random comes from the ``numpy.random.Generator`` passed
in. Images are uint8 RGB (H, W, 3); masks bool (H, W).
"""
from __future__ import annotations

import cv2
import numpy as np

from afrlift.elevator.frames import WindowFrame
from afrlift.vision.backgrounds import casing_background
from afrlift.vision.camera import WindowCamera
from afrlift.vision.camera_effects import apply_camera
from afrlift.vision.distractors import draw_distractors
from afrlift.vision.frame_style import FrameStyle
from afrlift.vision.sprite_bank import SpriteBank

_MAX_CACHE = 20_000


class Compositor:
    """Renders window frames with one camera and one sprite bank.

    ``camera``: the window's :class:`WindowCamera` (its width × height is the image size).
    ``bank``: sprites per material; a frame's ``material`` must be one of ``bank.materials``.
    Resized sprites are cached (by sprite, orientation and pixel size), which makes rendering
    many frames of the same camera cheap.
    """

    def __init__(self, camera: WindowCamera, bank: SpriteBank) -> None:
        self.camera = camera
        self.bank = bank
        self._premult = {m: [self._premultiplied(s.rgba) for s in lst] for m, lst in bank.sprites.items()}
        self._area = {m: np.array([s.area for s in lst], float) for m, lst in bank.sprites.items()}
        self._cache: dict[tuple, np.ndarray] = {}

    @staticmethod
    def _premultiplied(rgba: np.ndarray) -> np.ndarray:
        f = rgba.astype(np.float32) / 255.0
        f[..., :3] *= f[..., 3:4]
        return f

    def _sized_sprite(self, material: str, idx: int, orient: int, r_px: float) -> np.ndarray:
        """Premultiplied RGBA float32 (h, w, 4) of sprite ``idx`` in orientation ``orient`` (0..7)
        scaled so its contour area is pi r_px^2. Sizes are quantised to 1/8 px of radius."""
        rq = max(1, int(round(r_px * 8)))
        key = (material, idx, orient, rq)
        out = self._cache.get(key)
        if out is not None:
            return out
        src = self._premult[material][idx]
        if orient & 4:
            src = src[:, ::-1]
        src = np.rot90(src, orient & 3)
        scale = np.sqrt(np.pi * (rq / 8.0) ** 2 / self._area[material][idx])
        h, w = src.shape[:2]
        nh, nw = max(1, int(round(h * scale))), max(1, int(round(w * scale)))
        interp = cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR
        out = cv2.resize(np.ascontiguousarray(src), (nw, nh), interpolation=interp)
        if out.ndim == 2:
            out = out[..., None]
        # the area of (alpha >= 0.5) after resizing matches pi r^2 to a few per cent (tested);
        # at r < ~1.5 px pixelisation dominates, as it would in a real camera
        if len(self._cache) > _MAX_CACHE:
            self._cache.clear()
        self._cache[key] = out
        return out

    @staticmethod
    def _motion_blur(sprite: np.ndarray, du: float, dv: float) -> np.ndarray:
        """Smear a premultiplied sprite along the pixel displacement (du, dv) over the exposure."""
        length = float(np.hypot(du, dv))
        if length < 1.0:
            return sprite
        n = int(np.ceil(length)) | 1
        pad = n // 2 + 1
        k = np.zeros((2 * pad + 1, 2 * pad + 1), np.float32)
        c = pad
        steps = max(2, int(np.ceil(length * 2)) + 1)
        for t in np.linspace(-0.5, 0.5, steps):  # a line kernel from -L/2 to +L/2
            cv2.circle(k, (int(round(c + t * du)), int(round(c + t * dv))), 0, 1.0, -1)
        k /= k.sum()
        padded = cv2.copyMakeBorder(sprite, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=0)
        out = cv2.filter2D(padded, -1, k, borderType=cv2.BORDER_CONSTANT)
        return out if out.ndim == 3 else out[..., None]

    def render(self, frame: WindowFrame, style: FrameStyle, rng: np.random.Generator,
               *, background: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Algorithm 2 for one frame -> (image uint8 RGB (H, W, 3), mask bool (H, W)).

        ``background`` (float32 RGB (H, W, 3), 0..255) overrides the style's casing background."""
        if frame.material not in self._premult:
            raise ValueError(f"frame.material must be one of {self.bank.materials!r}, got {frame.material!r}")
        cam = self.camera
        H, W = cam.height, cam.width
        if background is None:
            canvas = casing_background(style.background, style.background_seed, H, W)
            if style.distractors:
                draw_distractors(canvas, style.distractors, np.random.default_rng([style.background_seed, 1]))
        else:
            if background.shape != (H, W, 3):
                raise ValueError(f"background must have shape {(H, W, 3)}, got {background.shape}")
            canvas = background.astype(np.float32, copy=True)
        canvas = canvas / 255.0
        mask = np.zeros((H, W), bool)
        n = len(frame)
        if n:
            col, row = cam.window_to_pixels(frame.u, frame.w)
            r_px = cam.metres_to_pixels(frame.radius)
            sx, sz = cam.px_per_m
            du = frame.vu * style.exposure_s * sx
            dv = -frame.vw * style.exposure_s * sz       # rows run down
            n_spr = len(self._premult[frame.material])
            idx = rng.integers(0, n_spr, n)
            orient = rng.integers(0, 8, n)
            # sprite colours vary a little from particle to particle (moisture, dirt)
            shade = rng.uniform(0.85, 1.1, n).astype(np.float32)
            for k in np.argsort(-frame.depth, kind="stable"):    # far first, nearest last
                spr = self._sized_sprite(frame.material, int(idx[k]), int(orient[k]), float(r_px[k]))
                spr = self._motion_blur(spr, float(du[k]), float(dv[k]))
                h, w = spr.shape[:2]
                top = int(np.floor(row[k] - h / 2.0 + 0.5))
                left = int(np.floor(col[k] - w / 2.0 + 0.5))
                r0, c0 = max(top, 0), max(left, 0)
                r1, c1 = min(top + h, H), min(left + w, W)
                if r0 >= r1 or c0 >= c1:
                    continue
                piece = spr[r0 - top:r1 - top, c0 - left:c1 - left]
                a = piece[..., 3:4]
                region = canvas[r0:r1, c0:c1]
                region *= 1.0 - a
                region += piece[..., :3] * shade[k]
                mask[r0:r1, c0:c1] |= a[..., 0] >= 0.5
        return apply_camera(canvas * 255.0, mask, style, rng)
