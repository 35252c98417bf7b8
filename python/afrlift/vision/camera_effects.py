"""What the camera and the plexiglass do to a composited frame (the last step of Algorithm 2).

In order: the camera's pose (a small roll and zoom about the image centre, applied to image and
mask alike), the light (gain, white balance, colour temperature, a linear gradient, vignetting),
a bright reflection band on the window (screen-blended: it washes out what lies behind it, the
material stays material), camera shake (a whole-frame line blur), lens defocus, the tone curve
(gamma), sensor noise, 8-bit quantisation and JPEG compression. Each step is a plain function
of a float32 RGB image in 0..255, so it can be applied to any frame, rendered or not.
"""
from __future__ import annotations

import cv2
import numpy as np

from afrlift.vision.frame_style import FrameStyle


def camera_pose(image: np.ndarray, mask: np.ndarray, rotation_deg: float, scale: float
                ) -> tuple[np.ndarray, np.ndarray]:
    """Roll by ``rotation_deg`` and zoom by ``scale`` about the centre: (image float32 (H, W, 3),
    mask bool (H, W)). The border is mirrored in both, so the mask stays the image's."""
    if abs(rotation_deg) < 1e-6 and abs(scale - 1.0) < 1e-6:
        return image, mask
    h, w = mask.shape
    m = cv2.getRotationMatrix2D(((w - 1) / 2.0, (h - 1) / 2.0), float(rotation_deg), float(scale))
    flags = dict(flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT_101)
    img = cv2.warpAffine(np.ascontiguousarray(image, np.float32), m, (w, h), **flags)
    warped = cv2.warpAffine(mask.astype(np.float32), m, (w, h), **flags)
    return img, warped >= 0.5


def lighting(img: np.ndarray, style: FrameStyle) -> np.ndarray:
    """Gain, white balance (``tint``), colour temperature (``warmth``), light gradient and
    vignetting."""
    h, w = img.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    u, v = xx / w - 0.5, yy / h - 0.5
    ramp = np.cos(style.light_angle) * u + np.sin(style.light_angle) * v
    light = style.gain * (1.0 + style.light_gradient * 2.0 * ramp)
    if style.vignette:
        light = light * (1.0 - style.vignette * (u * u + v * v) / 0.5)
    colour = np.asarray(style.tint, np.float32) * np.array(
        [1.0 + style.warmth, 1.0 + 0.2 * style.warmth, 1.0 - style.warmth], np.float32)
    return img * light[..., None] * colour[None, None]


def glare_band(img: np.ndarray, strength: float, rng: np.random.Generator) -> np.ndarray:
    """A reflection on the plexiglass: a soft bright band at a random angle and place, of peak
    opacity ``strength``, screen-blended over the image (sometimes a thinner second one beside)."""
    if strength <= 0:
        return img
    h, w = img.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    angle = rng.uniform(0, np.pi)
    cx, cy = rng.uniform(0.1, 0.9) * w, rng.uniform(0.1, 0.9) * h
    dist = (xx - cx) * np.sin(angle) - (yy - cy) * np.cos(angle)
    width = rng.uniform(0.03, 0.15) * np.hypot(h, w)
    profile = np.exp(-(dist / width) ** 2)
    if rng.random() < 0.5:
        gap = width * rng.uniform(1.5, 3.0)
        profile = profile + 0.6 * np.exp(-((dist - gap) / (0.3 * width)) ** 2)
    along = (xx - cx) * np.cos(angle) + (yy - cy) * np.sin(angle)
    profile = profile * (0.6 + 0.4 * np.cos(along / np.hypot(h, w) * rng.uniform(1, 4) + rng.uniform(0, 6.3)))
    alpha = np.clip(strength * profile, 0, 1)[..., None]
    tint = np.array([255.0, 255.0, 255.0], np.float32) * rng.uniform(0.9, 1.0, 3).astype(np.float32)
    return img + (tint - img) * alpha


def shake(img: np.ndarray, length_px: float, rng: np.random.Generator) -> np.ndarray:
    """Whole-frame motion blur: a line kernel of ``length_px`` at a random angle."""
    if length_px < 0.5:
        return img
    n = int(np.ceil(length_px)) | 1
    k = np.zeros((n + 2, n + 2), np.float32)
    c = (n + 1) / 2.0
    a = rng.uniform(0, np.pi)
    for t in np.linspace(-length_px / 2, length_px / 2, max(3, 2 * n + 1)):
        k[int(round(c + t * np.sin(a))), int(round(c + t * np.cos(a)))] += 1.0
    return cv2.filter2D(img, -1, k / k.sum(), borderType=cv2.BORDER_REFLECT_101)


def sensor(img: np.ndarray, style: FrameStyle, rng: np.random.Generator) -> np.ndarray:
    """Defocus, gamma, noise, 8-bit quantisation and JPEG: float32 0..255 -> uint8 RGB."""
    if style.defocus_px > 0.05:
        img = cv2.GaussianBlur(img, (0, 0), style.defocus_px)
    if abs(style.gamma - 1.0) > 1e-6:
        img = 255.0 * np.power(np.clip(img, 0, 255) / 255.0, 1.0 / style.gamma)
    if style.noise_sigma > 0:
        img = img + rng.normal(0.0, style.noise_sigma, img.shape).astype(np.float32)
    out = np.clip(np.round(img), 0, 255).astype(np.uint8)
    if style.jpeg_quality > 0:
        ok, buf = cv2.imencode(".jpg", cv2.cvtColor(out, cv2.COLOR_RGB2BGR),
                               [cv2.IMWRITE_JPEG_QUALITY, int(style.jpeg_quality)])
        out = cv2.cvtColor(cv2.imdecode(buf, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
    return out


def apply_camera(img: np.ndarray, mask: np.ndarray, style: FrameStyle, rng: np.random.Generator
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Every step of the module docstring on a float32 RGB (H, W, 3) frame in 0..255 and its
    mask -> (uint8 RGB image, bool mask)."""
    img, mask = camera_pose(img, mask, style.rotation_deg, style.scale)
    img = lighting(img, style)
    img = glare_band(img, style.glare, rng)
    img = shake(img, style.shake_px, rng)
    return sensor(img, style, rng), mask
