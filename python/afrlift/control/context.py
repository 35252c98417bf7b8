"""The operating context of one episode: material, particle size distribution, infeed rate.

The state space of the article (Fig. 10) is the belt speed plus these. Contexts are drawn at
``reset`` from a :class:`DiscreteContexts` set (laptop scale: a few PSDs per material) or a
:class:`DirichletContexts` distribution (full scale: continuous PSDs on a 1 % grid, so that
repeated states still hit the outcome store).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol, Sequence

import numpy as np

PSD_RADII = (0.03, 0.015, 0.005)
"""Particle radii [m] the PSD fractions refer to (article Table 2)."""
MATERIALS = ("wood", "paper")
"""Material names of the article, in the order the observation encodes them (0, 1)."""


@dataclass(frozen=True)
class ElevatorContext:
    """Material, PSD (mass fractions over :data:`PSD_RADII`, summing to 1) and infeed rate
    (feed velocity [m/s], article: 0.5)."""

    material: str
    psd: tuple[float, float, float]
    infeed_rate: float = 0.5

    def __post_init__(self) -> None:
        if not isinstance(self.material, str) or not self.material:
            raise ValueError(f"ElevatorContext.material = {self.material!r} must be a material "
                             f"name such as {MATERIALS}")
        psd = tuple(float(p) for p in self.psd)
        if len(psd) != len(PSD_RADII):
            raise ValueError(f"ElevatorContext.psd = {self.psd!r} must have {len(PSD_RADII)} "
                             f"fractions (radii {PSD_RADII} m)")
        if any(not math.isfinite(p) or p < 0.0 or p > 1.0 for p in psd) or abs(sum(psd) - 1) > 1e-6:
            raise ValueError(f"ElevatorContext.psd = {self.psd!r} must be fractions in [0, 1] "
                             f"summing to 1")
        object.__setattr__(self, "psd", psd)
        if not math.isfinite(self.infeed_rate) or not 0.0 < self.infeed_rate <= 10.0:
            raise ValueError(f"ElevatorContext.infeed_rate = {self.infeed_rate!r} m/s is outside "
                             f"the allowed range (0, 10]")

    @property
    def key(self) -> str:
        """A short stable text key, e.g. ``wood|0.21,0.17,0.62|0.5``."""
        return (f"{self.material}|{','.join(f'{p:.4g}' for p in self.psd)}|"
                f"{self.infeed_rate:.4g}")

    def to_dict(self) -> dict:
        return {"material": self.material, "psd": list(self.psd), "infeed_rate": self.infeed_rate}

    @classmethod
    def from_dict(cls, d: dict) -> "ElevatorContext":
        return cls(material=d["material"], psd=tuple(d["psd"]),
                   infeed_rate=float(d.get("infeed_rate", 0.5)))


class ContextSampler(Protocol):
    """Anything with ``sample(rng) -> ElevatorContext`` (picklable, for worker processes)."""

    def sample(self, rng: np.random.Generator) -> ElevatorContext: ...


@dataclass(frozen=True)
class DiscreteContexts:
    """A finite set of contexts, drawn uniformly."""

    contexts: tuple[ElevatorContext, ...]

    def __post_init__(self) -> None:
        cs = tuple(self.contexts)
        if not cs or not all(isinstance(c, ElevatorContext) for c in cs):
            raise ValueError(f"DiscreteContexts.contexts must be a non-empty sequence of "
                             f"ElevatorContext, got {self.contexts!r}")
        object.__setattr__(self, "contexts", cs)

    def sample(self, rng: np.random.Generator) -> ElevatorContext:
        return self.contexts[int(rng.integers(len(self.contexts)))]


def psd_distance(a: Sequence[float], b: Sequence[float]) -> float:
    """Largest difference of two PSDs' fractions."""
    return float(np.max(np.abs(np.asarray(a, float) - np.asarray(b, float))))


@dataclass(frozen=True)
class DirichletContexts:
    """Material drawn uniformly from ``materials``; PSD from a Dirichlet(``alpha``) rounded to
    ``resolution``; PSDs closer than ``min_distance`` (largest fraction difference) to any of
    ``exclude`` are redrawn (hold-out PSDs for evaluation)."""

    materials: tuple[str, ...] = MATERIALS
    alpha: tuple[float, float, float] = (1.0, 1.0, 1.0)
    resolution: float = 0.01
    infeed_rate: float = 0.5
    exclude: tuple[tuple[float, float, float], ...] = field(default=())
    min_distance: float = 0.05

    def __post_init__(self) -> None:
        if not self.materials:
            raise ValueError("DirichletContexts.materials must name at least one material")
        if len(self.alpha) != 3 or any(not (a > 0 and math.isfinite(a)) for a in self.alpha):
            raise ValueError(f"DirichletContexts.alpha = {self.alpha!r} must be 3 positive numbers")
        if not 0.0 < self.resolution <= 0.5:
            raise ValueError(f"DirichletContexts.resolution = {self.resolution!r} is outside "
                             f"the allowed range (0, 0.5]")
        if not 0.0 <= self.min_distance < 1.0:
            raise ValueError(f"DirichletContexts.min_distance = {self.min_distance!r} is outside "
                             f"the allowed range [0, 1)")

    def _round(self, p: np.ndarray) -> tuple[float, float, float]:
        steps = int(round(1.0 / self.resolution))
        q = np.floor(p * steps).astype(int)
        rest = steps - int(q.sum())  # largest remainders get the leftover steps
        order = np.argsort(-(p * steps - q), kind="stable")
        q[order[:rest]] += 1
        return tuple(float(v) / steps for v in q)

    def sample(self, rng: np.random.Generator) -> ElevatorContext:
        material = self.materials[int(rng.integers(len(self.materials)))]
        for _ in range(10_000):
            psd = self._round(rng.dirichlet(self.alpha))
            if all(psd_distance(psd, e) >= self.min_distance for e in self.exclude):
                return ElevatorContext(material, psd, self.infeed_rate)
        raise ValueError(f"DirichletContexts.exclude {self.exclude} with min_distance "
                         f"{self.min_distance} leaves no PSD to draw")
