"""PSD: the particle size distribution over discrete radii (LIGGGHTS particledistribution/discrete).

Fractions are mass fractions by default (LIGGGHTS' convention) or count fractions by option;
they must be non-negative and sum to 1 (within 1e-6).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from afrlift.validation import require, require_choice, require_known_keys

_OWNER = "PSD"
DEFAULT_RADII = (0.03, 0.015, 0.005)


@dataclass(frozen=True)
class PSD:
    """Discrete size distribution.

    ``radii`` [m] (article: 0.03, 0.015, 0.005); ``fractions`` [-] of the same length;
    ``basis``: ``"mass"`` (default) or ``"count"``.
    """

    fractions: tuple[float, ...] = (1 / 3, 1 / 3, 1 / 3)
    radii: tuple[float, ...] = DEFAULT_RADII
    basis: str = "mass"

    def __post_init__(self) -> None:
        object.__setattr__(self, "fractions", tuple(float(f) for f in self.fractions))
        object.__setattr__(self, "radii", tuple(float(r) for r in self.radii))
        require_choice(_OWNER, "basis", self.basis, ("mass", "count"), sentence=False)
        require(len(self.radii) > 0 and len(self.fractions) == len(self.radii), _OWNER,
                "fractions", self.fractions, f"one entry per radius {self.radii!r}")
        for k, r in enumerate(self.radii):
            require(math.isfinite(r) and 1e-4 <= r <= 1.0, _OWNER, f"radii[{k}]", r, "[1e-4, 1.0] m")
        for f in self.fractions:
            require(math.isfinite(f) and f >= 0, _OWNER, "fractions", self.fractions,
                    f"each in [0, 1] (not {f!r}), sum 1")
        s = sum(self.fractions)
        require(abs(s - 1.0) <= 1e-6, _OWNER, "fractions", self.fractions,
                f"sum 1 within 1e-6 (the sum is {s!r})")

    def mass_fractions(self) -> np.ndarray:
        """Mass fractions per radius [-] (independent of density for one material)."""
        f = np.asarray(self.fractions)
        if self.basis == "mass":
            return f.copy()
        m = f * np.asarray(self.radii) ** 3
        return m / m.sum()

    def count_fractions(self) -> np.ndarray:
        """Number fractions per radius [-]."""
        f = np.asarray(self.fractions)
        if self.basis == "count":
            return f.copy()
        c = f / np.asarray(self.radii) ** 3
        return c / c.sum()

    def mean_particle_mass(self, density: float) -> float:
        """Mean mass of one particle [kg] at particle density [kg/m^3]."""
        vol = 4.0 / 3.0 * math.pi * np.asarray(self.radii) ** 3
        return float(np.sum(self.count_fractions() * vol) * density)

    def to_dict(self) -> dict:
        return {"fractions": list(self.fractions), "radii": list(self.radii), "basis": self.basis}

    @classmethod
    def from_dict(cls, d: dict) -> "PSD":
        d = dict(d)
        if "fractions" in d:
            d["fractions"] = tuple(d["fractions"])
        if "radii" in d:
            d["radii"] = tuple(d["radii"])
        require_known_keys(_OWNER, d, (f.name for f in fields(cls)))
        return cls(**d)
