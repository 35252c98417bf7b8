"""Procedural "photos" of single particles on a plain blue backdrop, the input of Algorithm 1.

afrlift ships no photos and downloads none, so these stand in for the article's ~500 camera
shots of single particles. Each photo is uint8 RGB (size, size, 3) with one particle on a
plain, slightly uneven blue background (with a soft shadow), and the exact particle mask it was
drawn with, so Algorithm 1 can be checked against a known answer.

* wood chips: angular, irregular flakes (a jittered polygon with rough edges, elongated along
  the grain), wood colours, grain lines warped along the long axis, occasional bark, shading
  from a light direction and darker edges;
* paper scraps: thin irregular sheets with torn edges, paper colours (white, newsprint, grey,
  brown card), fibres, print marks (lines of text-like dashes, ink blobs), a fold.

Everything is drawn from a ``numpy.random.Generator``; the same seed gives the same photos.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from afrlift.validation import require_choice, require_number

MATERIALS = ("wood", "paper")
_SS = 4  # supersampling of outlines, for anti-aliased edges


@dataclass(frozen=True)
class Photo:
    """``image``: uint8 RGB (H, W, 3); ``mask``: bool (H, W), where the particle is (alpha >= 0.5)."""

    image: np.ndarray
    mask: np.ndarray
    material: str


def _smooth_noise(rng: np.random.Generator, shape: tuple[int, int], cells: int) -> np.ndarray:
    """Smooth noise in [-1, 1] of ``shape``: a coarse random grid upsampled bicubically."""
    coarse = rng.uniform(-1, 1, size=(cells + 3, cells + 3)).astype(np.float32)
    big = cv2.resize(coarse, (shape[1] + 0, shape[0] + 0), interpolation=cv2.INTER_CUBIC)
    return np.clip(big, -1, 1)


def _background(rng: np.random.Generator, size: int) -> np.ndarray:
    """Plain blue backdrop, float32 RGB in 0..255, slightly uneven."""
    base = np.array([rng.uniform(20, 45), rng.uniform(55, 85), rng.uniform(140, 185)], np.float32)
    uneven = 1.0 + 0.08 * _smooth_noise(rng, (size, size), 3)
    return base[None, None, :] * uneven[..., None]


def _rough_polygon(rng: np.random.Generator, n_vertices: int, aspect: float, radius: float,
                   jitter: float, roughness: float, centre: float) -> np.ndarray:
    """Vertices (K, 2) [px] of an irregular closed outline: a jittered polygon on an ellipse,
    edges subdivided with perpendicular noise (``roughness`` as a fraction of radius)."""
    ang = np.sort(rng.uniform(0, 2 * np.pi, n_vertices))
    ang += np.linspace(0, 2 * np.pi, n_vertices, endpoint=False) * 0.5 - ang * 0.5  # spread out
    ang = np.sort(ang % (2 * np.pi))
    r = radius * (1 + rng.uniform(-jitter, jitter, n_vertices))
    pts = np.stack([r * np.cos(ang) * np.sqrt(aspect), r * np.sin(ang) / np.sqrt(aspect)], 1)
    out = []
    for k in range(n_vertices):
        a, b = pts[k], pts[(k + 1) % n_vertices]
        m = 6
        t = np.linspace(0, 1, m, endpoint=False)[:, None]
        seg = a + t * (b - a)
        normal = np.array([-(b - a)[1], (b - a)[0]]) / (np.linalg.norm(b - a) + 1e-9)
        seg = seg + normal * rng.normal(0, roughness * radius, (m, 1)) * (t > 0)
        out.append(seg)
    pts = np.concatenate(out)
    rot = rng.uniform(0, 2 * np.pi)
    c, s = np.cos(rot), np.sin(rot)
    pts = pts @ np.array([[c, s], [-s, c]])
    return pts + centre + rng.uniform(-0.05, 0.05, 2) * radius


def _alpha_from_polygon(pts: np.ndarray, size: int) -> np.ndarray:
    """Anti-aliased coverage in [0, 1] (size, size) of a polygon [px]."""
    big = np.zeros((size * _SS, size * _SS), np.uint8)
    cv2.fillPoly(big, [np.round(pts * _SS).astype(np.int32)], 255, lineType=cv2.LINE_8)
    return cv2.resize(big, (size, size), interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0


def _hsv_colour(h_deg: float, s: float, v: float) -> np.ndarray:
    hsv = np.array([[[h_deg / 2.0, s * 255, v * 255]]], np.float32).astype(np.uint8)
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0].astype(np.float32)


def _shading(rng: np.random.Generator, alpha: np.ndarray, strength: float) -> np.ndarray:
    """Directional light plus darker edges, a multiplicative field (size, size)."""
    size = alpha.shape[0]
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32) / size - 0.5
    th = rng.uniform(0, 2 * np.pi)
    light = 1.0 + strength * (np.cos(th) * xx + np.sin(th) * yy) * 2
    dist = cv2.distanceTransform((alpha > 0.5).astype(np.uint8), cv2.DIST_L2, 5)
    edge = 1.0 - 0.25 * np.exp(-dist / 3.0)
    return light * edge


def wood_chip_photo(rng: np.random.Generator, size: int = 192) -> Photo:
    """One wood chip photo (see the module docstring)."""
    radius = size * rng.uniform(0.20, 0.32)
    aspect = rng.uniform(1.2, 2.6)
    pts = _rough_polygon(rng, int(rng.integers(6, 13)), aspect, radius, 0.22, 0.025, size / 2)
    alpha = _alpha_from_polygon(pts, size)
    # grain: stripes across the chip's long axis direction, warped along it
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    d = pts - pts.mean(0)
    axis = np.linalg.eigh(d.T @ d)[1][:, -1]  # long axis of the outline
    s = xx * axis[0] + yy * axis[1]
    t = -xx * axis[1] + yy * axis[0]
    period = rng.uniform(3.0, 8.0)
    warp = 6.0 * _smooth_noise(rng, (size, size), 4)
    grain = np.sin(2 * np.pi * (t + warp + 0.05 * s) / period)
    lines = (grain > 0.85).astype(np.float32) * rng.uniform(0.08, 0.2)
    base = _hsv_colour(rng.uniform(18, 38), rng.uniform(0.30, 0.62), rng.uniform(0.55, 0.88))
    colour = base[None, None] * (1 + 0.08 * grain[..., None] - lines[..., None]
                                 + 0.10 * _smooth_noise(rng, (size, size), 5)[..., None])
    if rng.random() < 0.3:  # a patch of darker bark
        bark = (_smooth_noise(rng, (size, size), 3) > 0.35).astype(np.float32)
        bark = cv2.GaussianBlur(bark, (0, 0), 2)[..., None]
        colour = colour * (1 - bark) + _hsv_colour(rng.uniform(15, 30), 0.5, 0.35)[None, None] * bark
    colour *= _shading(rng, alpha, rng.uniform(0.1, 0.3))[..., None]
    return _finish(rng, colour, alpha, "wood")


def paper_scrap_photo(rng: np.random.Generator, size: int = 192) -> Photo:
    """One paper scrap photo (see the module docstring)."""
    radius = size * rng.uniform(0.19, 0.28)
    aspect = rng.uniform(1.0, 3.0)
    pts = _rough_polygon(rng, int(rng.integers(4, 8)), aspect, radius, 0.30, 0.04, size / 2)
    alpha = _alpha_from_polygon(pts, size)
    kind = rng.choice(4, p=[0.35, 0.3, 0.2, 0.15])
    base = [_hsv_colour(rng.uniform(30, 60), rng.uniform(0.0, 0.06), rng.uniform(0.88, 0.98)),   # white
            _hsv_colour(rng.uniform(35, 55), rng.uniform(0.06, 0.15), rng.uniform(0.78, 0.90)),  # newsprint
            _hsv_colour(rng.uniform(0, 60), rng.uniform(0.0, 0.05), rng.uniform(0.6, 0.78)),     # grey
            _hsv_colour(rng.uniform(22, 35), rng.uniform(0.35, 0.55), rng.uniform(0.55, 0.75)),  # card
            ][kind]
    colour = np.broadcast_to(base, (size, size, 3)).astype(np.float32).copy()
    canvas = np.zeros((size, size), np.float32)
    for _ in range(int(rng.integers(40, 120))):  # fibres: short thin lines
        p0 = rng.uniform(0, size, 2)
        p1 = p0 + rng.normal(0, 6, 2)
        cv2.line(canvas, tuple(int(v) for v in p0), tuple(int(v) for v in p1),
                 float(rng.uniform(-1, 1)), 1, cv2.LINE_AA)
    colour *= (1 + 0.06 * canvas)[..., None]
    if rng.random() < 0.8:  # print: lines of text-like dashes, maybe a coloured blob
        ink = np.zeros((size, size), np.float32)
        th = rng.uniform(0, np.pi)
        gap = rng.uniform(6, 12)
        for row in np.arange(-size, size, gap):
            x = -size
            while x < size:
                ln = rng.uniform(2, 9)
                if rng.random() < 0.8:
                    a = np.array([x, row]); b = np.array([x + ln, row])
                    c, s = np.cos(th), np.sin(th)
                    R = np.array([[c, -s], [s, c]])
                    a, b = R @ a + size / 2, R @ b + size / 2
                    cv2.line(ink, tuple(int(v) for v in a), tuple(int(v) for v in b), 1.0,
                             int(rng.integers(1, 3)), cv2.LINE_AA)
                x += ln + rng.uniform(1, 4)
        tone = rng.uniform(0.45, 0.8)
        colour *= (1 - tone * ink)[..., None]
        if rng.random() < 0.4:
            blob = (_smooth_noise(rng, (size, size), 3) > 0.5).astype(np.float32)[..., None]
            # ink of any hue but the backdrop's blue (a real user would pick a backdrop unlike the ink)
            hue = float(rng.choice([rng.uniform(0, 170), rng.uniform(280, 360)]))
            colour = colour * (1 - 0.6 * blob) + 0.6 * blob * _hsv_colour(hue, 0.8, 0.7)
    # a fold: one side a little darker
    n = rng.normal(size=2); n /= np.linalg.norm(n)
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32) - size / 2
    fold = ((xx * n[0] + yy * n[1]) > rng.uniform(-radius, radius)).astype(np.float32)
    colour *= (1 - rng.uniform(0.0, 0.15) * cv2.GaussianBlur(fold, (0, 0), 1.5))[..., None]
    colour *= _shading(rng, alpha, rng.uniform(0.05, 0.2))[..., None]
    return _finish(rng, colour, alpha, "paper")


def _finish(rng: np.random.Generator, colour: np.ndarray, alpha: np.ndarray, material: str) -> Photo:
    """Particle over the backdrop (with a soft shadow), camera noise, quantised to uint8."""
    size = alpha.shape[0]
    bg = _background(rng, size)
    off = rng.integers(2, 7, 2)
    shadow = np.roll(alpha, tuple(int(v) for v in off), axis=(0, 1))
    bg *= (1 - 0.25 * cv2.GaussianBlur(shadow, (0, 0), 3))[..., None]
    img = bg * (1 - alpha[..., None]) + np.clip(colour, 0, 255) * alpha[..., None]
    img += rng.normal(0, 2.0, img.shape)
    return Photo(image=np.clip(np.round(img), 0, 255).astype(np.uint8), mask=alpha >= 0.5,
                 material=material)


def procedural_photo(material: str, rng: np.random.Generator, size: int = 192) -> Photo:
    """A photo of one ``material`` ("wood" or "paper") particle."""
    require_choice("", "material", material, MATERIALS)
    require_number("", "size", size, 48, 2048, integer=True)
    return wood_chip_photo(rng, size) if material == "wood" else paper_scrap_photo(rng, size)


def procedural_photos(material: str, n: int, seed: int, size: int = 192) -> list[Photo]:
    """``n`` photos of ``material``; photo k depends only on (material, seed, k), so a bank of
    300 starts with the same photos as a bank of 30."""
    require_choice("", "material", material, MATERIALS)
    require_number("", "n", n, 1, 100_000, integer=True)
    require_number("", "seed", seed, 0, None, integer=True)
    salt = MATERIALS.index(material)
    return [procedural_photo(material, np.random.default_rng([seed, salt, k]), size) for k in range(n)]
