"""What varies from one synthetic camera frame to the next, and the ranges it is drawn from.

A :class:`FrameStyle` is one frame's draw: the casing background (family and seed), the
non-material distractors on it, the lighting (gain, white balance, colour temperature, light
gradient, vignetting), a reflection band on the plexiglass, the exposure (per-particle motion
blur) and camera shake, defocus, gamma, sensor noise, JPEG quality, and a small camera
rotation and scale. :class:`StyleRanges` is where it is drawn from.

``StyleRanges.training()`` is domain randomisation (Tobin et al. 2017; Dwibedi et al.,
Cut-Paste-Learn, 2017): every axis varies widely, so that the network learns the particles and
not the look of one camera. ``StyleRanges.shifted()`` is the stand-in for a real camera: it lies
outside the training ranges on *every* axis (casing families never shown in training, and
stronger light, tint, colour shift, gamma, vignetting, glare, blur, noise, compression, rotation,
scale and clutter than any training frame), so its dice measures transfer, not interpolation.

Ranges of two-sided axes are magnitudes (``gain_change`` = |ln gain|, ``gamma_change`` =
|ln gamma|, ``warmth``, ``rotation_deg``, ``scale_change`` = |ln scale|): each draw takes a
magnitude from the range and a random sign, so "outside the training range" holds on both sides.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import numpy as np

from afrlift.validation import require, require_choice, require_pair

BACKGROUND_FAMILIES = ("steel", "dark_steel", "stained", "concrete", "dusty", "noise", "plate",
                       "flaking", "painted", "rusty")
"""Casing looks (:mod:`afrlift.vision.backgrounds`); training uses the first eight, the shifted
set the last two."""

STYLE_VERSION = 4
"""Changes whenever the same :class:`FrameStyle` or :class:`StyleRanges` renders other pixels
(caches of rendered frames include it in their key)."""


@dataclass(frozen=True)
class FrameStyle:
    """One frame's camera and scene conditions (defaults: the neutral value of each axis).

    ``background``: family name, ``background_seed``: its texture seed; ``gain``: overall
    brightness factor; ``tint``: RGB white-balance factors (3,); ``warmth``: colour temperature
    shift (> 0 warmer: red up, blue down, by up to ``warmth`` relative); ``light_gradient``:
    strength of a linear light fall-off across the frame and ``light_angle`` [rad] its
    direction; ``vignette``: relative darkening at the image corners; ``glare``: peak
    opacity of a bright reflection band on the window (0: none); ``exposure_s``: shutter time
    [s] for per-particle motion blur (blur length = speed * exposure); ``shake_px``: length
    [px] of a whole-frame motion blur (camera shake); ``defocus_px``: Gaussian sigma [px] of
    the lens; ``gamma``: tone curve out = in^(1/gamma); ``noise_sigma``: sensor noise std on
    0..255; ``jpeg_quality``: 1..100, or 0 for no compression; ``rotation_deg``, ``scale``:
    camera roll [deg] and zoom about the image centre (image and mask alike);
    ``distractors``: how many non-material items (seams, dust streaks, bucket edges) are drawn
    on the casing.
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
    warmth: float = 0.0
    vignette: float = 0.0
    glare: float = 0.0
    shake_px: float = 0.0
    gamma: float = 1.0
    rotation_deg: float = 0.0
    scale: float = 1.0
    distractors: int = 0

    def to_dict(self) -> dict:
        d = asdict(self)
        d["tint"] = list(self.tint)
        return d


# the numeric axes of StyleRanges: (name, lowest, highest allowed); "beyond" training is
# above it for all but jpeg_quality (lower quality is the harsher camera)
_AXES = (("gain_change", 0.0, 1.0), ("tint_spread", 0.0, 0.5), ("warmth", 0.0, 0.5),
         ("light_gradient", 0.0, 1.0), ("vignette", 0.0, 0.9), ("glare", 0.0, 0.9),
         ("exposure_s", 0.0, 0.05), ("shake_px", 0.0, 10.0), ("defocus_px", 0.0, 5.0),
         ("gamma_change", 0.0, 1.0), ("noise_sigma", 0.0, 60.0), ("jpeg_quality", 0, 100),
         ("rotation_deg", 0.0, 20.0), ("scale_change", 0.0, 0.5), ("distractors", 0, 20))


@dataclass(frozen=True)
class StyleRanges:
    """Ranges (low, high) each :class:`FrameStyle` axis is drawn from uniformly (magnitudes
    with a random sign for the two-sided axes, see the module docstring)."""

    backgrounds: tuple[str, ...]
    gain_change: tuple[float, float]
    tint_spread: tuple[float, float]
    light_gradient: tuple[float, float]
    exposure_s: tuple[float, float]
    defocus_px: tuple[float, float]
    noise_sigma: tuple[float, float]
    jpeg_quality: tuple[int, int]
    warmth: tuple[float, float] = (0.0, 0.0)
    vignette: tuple[float, float] = (0.0, 0.0)
    glare: tuple[float, float] = (0.0, 0.0)
    shake_px: tuple[float, float] = (0.0, 0.0)
    gamma_change: tuple[float, float] = (0.0, 0.0)
    rotation_deg: tuple[float, float] = (0.0, 0.0)
    scale_change: tuple[float, float] = (0.0, 0.0)
    distractors: tuple[int, int] = (0, 0)

    def __post_init__(self) -> None:
        require(len(self.backgrounds) > 0, "StyleRanges", "backgrounds", self.backgrounds,
                "at least one background family", sentence=True)
        for b in self.backgrounds:
            require_choice("StyleRanges", "backgrounds[...]", b, BACKGROUND_FAMILIES)
        for name, lo, hi in _AXES:
            require_pair("StyleRanges", name, getattr(self, name), lo, hi)

    @classmethod
    def training(cls) -> "StyleRanges":
        """Domain randomisation: the training distribution."""
        return cls(backgrounds=("steel", "dark_steel", "stained", "concrete", "dusty", "noise", "plate",
                                "flaking"),
                   gain_change=(0.0, 0.30), tint_spread=(0.0, 0.10), warmth=(0.0, 0.15),
                   light_gradient=(0.0, 0.35), vignette=(0.0, 0.35), glare=(0.0, 0.35),
                   exposure_s=(0.0, 0.002), shake_px=(0.0, 0.8), defocus_px=(0.0, 0.4),
                   gamma_change=(0.0, 0.25), noise_sigma=(0.0, 5.0), jpeg_quality=(70, 95),
                   rotation_deg=(0.0, 3.0), scale_change=(0.0, 0.05), distractors=(0, 4))

    @classmethod
    def shifted(cls) -> "StyleRanges":
        """The shifted test set: outside :meth:`training` on every axis."""
        return cls(backgrounds=("painted", "rusty"),
                   gain_change=(0.30, 0.40), tint_spread=(0.10, 0.14), warmth=(0.15, 0.22),
                   light_gradient=(0.35, 0.50), vignette=(0.35, 0.50), glare=(0.35, 0.50),
                   exposure_s=(0.002, 0.004), shake_px=(0.8, 1.5), defocus_px=(0.4, 0.8),
                   gamma_change=(0.25, 0.35), noise_sigma=(5.0, 9.0), jpeg_quality=(45, 69),
                   rotation_deg=(3.0, 5.0), scale_change=(0.05, 0.08), distractors=(5, 7))

    @classmethod
    def plain(cls) -> "StyleRanges":
        """One look only (steel casing, no camera effects beyond a little noise): the training
        distribution without randomisation, for comparisons."""
        return cls(backgrounds=("steel", "dark_steel"), gain_change=(0.0, 0.18), tint_spread=(0.0, 0.06),
                   light_gradient=(0.0, 0.3), exposure_s=(0.0, 0.002), defocus_px=(0.0, 0.4),
                   noise_sigma=(1.0, 5.0), jpeg_quality=(75, 95))

    def overlapping_axes(self, other: "StyleRanges") -> list[str]:
        """Axes on which ``other`` is not outside this one's range (beyond it: higher, or lower
        for ``jpeg_quality``; families: none in common). Empty for training vs shifted."""
        out = [] if not set(self.backgrounds) & set(other.backgrounds) else ["backgrounds"]
        for name, _, _ in _AXES:
            mine, theirs = getattr(self, name), getattr(other, name)
            beyond = theirs[1] <= mine[0] if name == "jpeg_quality" else theirs[0] >= mine[1]
            if not beyond:
                out.append(name)
        return out

    def to_dict(self) -> dict:
        return {f.name: list(getattr(self, f.name)) for f in fields(self)}

    def sample(self, rng: np.random.Generator) -> FrameStyle:
        def signed(rng_range) -> float:
            return float(rng.uniform(*rng_range) * rng.choice((-1.0, 1.0)))
        spread = rng.uniform(*self.tint_spread)
        tint = tuple(float(v) for v in 1.0 + rng.uniform(-spread, spread, 3))
        q = int(rng.integers(self.jpeg_quality[0], self.jpeg_quality[1] + 1))
        return FrameStyle(background=str(rng.choice(self.backgrounds)),
                          background_seed=int(rng.integers(2 ** 31)),
                          gain=float(np.exp(signed(self.gain_change))), tint=tint,
                          light_gradient=float(rng.uniform(*self.light_gradient)),
                          light_angle=float(rng.uniform(0, 2 * np.pi)),
                          exposure_s=float(rng.uniform(*self.exposure_s)),
                          defocus_px=float(rng.uniform(*self.defocus_px)),
                          noise_sigma=float(rng.uniform(*self.noise_sigma)), jpeg_quality=q,
                          warmth=signed(self.warmth), vignette=float(rng.uniform(*self.vignette)),
                          glare=float(rng.uniform(*self.glare)),
                          shake_px=float(rng.uniform(*self.shake_px)),
                          gamma=float(np.exp(signed(self.gamma_change))),
                          rotation_deg=signed(self.rotation_deg),
                          scale=float(np.exp(signed(self.scale_change))),
                          distractors=int(rng.integers(self.distractors[0], self.distractors[1] + 1)))
