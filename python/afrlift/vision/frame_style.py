"""What varies from one synthetic camera frame to the next, and the ranges it is drawn from.

A :class:`FrameStyle` is one frame's draw (background family and seed, lighting, exposure for
motion blur, defocus, noise, JPEG quality); :class:`StyleRanges` is where it is drawn from.
``StyleRanges.training()`` is the training distribution; ``StyleRanges.shifted()`` moves every
axis outside it (other casing paint, stronger and more tinted light, longer exposure, more
noise, harsher compression) for the shifted test set that stands in for real-camera images.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from afrlift.vision._checks import check_choice, check_interval

BACKGROUND_FAMILIES = ("steel", "dark_steel", "painted", "rusty", "stained")


@dataclass(frozen=True)
class FrameStyle:
    """One frame's camera and scene conditions.

    ``background``: family name, ``background_seed``: its texture seed; ``gain``: overall
    brightness factor; ``tint``: RGB white-balance factors (3,); ``light_gradient``: strength of
    a linear light fall-off across the frame and ``light_angle`` [rad] its direction;
    ``exposure_s``: shutter time [s] for motion blur (blur length = speed * exposure);
    ``defocus_px``: Gaussian sigma [px] of the lens; ``noise_sigma``: sensor noise std on 0..255;
    ``jpeg_quality``: 1..100, or 0 for no compression.
    """

    background: str
    background_seed: int
    gain: float
    tint: tuple[float, float, float]
    light_gradient: float
    light_angle: float
    exposure_s: float
    defocus_px: float
    noise_sigma: float
    jpeg_quality: int

    def to_dict(self) -> dict:
        d = asdict(self)
        d["tint"] = list(self.tint)
        return d


@dataclass(frozen=True)
class StyleRanges:
    """Ranges (low, high) each :class:`FrameStyle` field is drawn from uniformly."""

    backgrounds: tuple[str, ...]
    gain: tuple[float, float]
    tint_spread: tuple[float, float]
    light_gradient: tuple[float, float]
    exposure_s: tuple[float, float]
    defocus_px: tuple[float, float]
    noise_sigma: tuple[float, float]
    jpeg_quality: tuple[int, int]

    def __post_init__(self) -> None:
        if not self.backgrounds:
            raise ValueError("StyleRanges.backgrounds must name at least one family")
        for b in self.backgrounds:
            check_choice("StyleRanges.backgrounds[...]", b, BACKGROUND_FAMILIES)
        check_interval("StyleRanges.gain", self.gain, 0.1, 4.0)
        check_interval("StyleRanges.tint_spread", self.tint_spread, 0.0, 0.5)
        check_interval("StyleRanges.light_gradient", self.light_gradient, 0.0, 1.0)
        check_interval("StyleRanges.exposure_s", self.exposure_s, 0.0, 0.05)
        check_interval("StyleRanges.defocus_px", self.defocus_px, 0.0, 5.0)
        check_interval("StyleRanges.noise_sigma", self.noise_sigma, 0.0, 60.0)
        check_interval("StyleRanges.jpeg_quality", self.jpeg_quality, 0, 100)

    @classmethod
    def training(cls) -> "StyleRanges":
        return cls(backgrounds=("steel", "dark_steel"), gain=(0.8, 1.2), tint_spread=(0.0, 0.06),
                   light_gradient=(0.0, 0.3), exposure_s=(0.0, 0.002), defocus_px=(0.0, 0.4),
                   noise_sigma=(1.0, 5.0), jpeg_quality=(75, 95))

    @classmethod
    def shifted(cls) -> "StyleRanges":
        return cls(backgrounds=("painted", "rusty"), gain=(0.65, 1.35), tint_spread=(0.06, 0.12),
                   light_gradient=(0.3, 0.5), exposure_s=(0.002, 0.004), defocus_px=(0.4, 0.8),
                   noise_sigma=(5.0, 9.0), jpeg_quality=(55, 75))

    def sample(self, rng: np.random.Generator) -> FrameStyle:
        spread = rng.uniform(*self.tint_spread)
        tint = tuple(float(v) for v in 1.0 + rng.uniform(-spread, spread, 3))
        q = int(rng.integers(self.jpeg_quality[0], self.jpeg_quality[1] + 1))
        return FrameStyle(background=str(rng.choice(self.backgrounds)),
                          background_seed=int(rng.integers(2 ** 31)),
                          gain=float(rng.uniform(*self.gain)), tint=tint,
                          light_gradient=float(rng.uniform(*self.light_gradient)),
                          light_angle=float(rng.uniform(0, 2 * np.pi)),
                          exposure_s=float(rng.uniform(*self.exposure_s)),
                          defocus_px=float(rng.uniform(*self.defocus_px)),
                          noise_sigma=float(rng.uniform(*self.noise_sigma)), jpeg_quality=q)
