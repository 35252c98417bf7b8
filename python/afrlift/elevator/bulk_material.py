"""MaterialConfig: one bulk material of the feed, as the contact parameters of its particles
(LIGGGHTS' meaning, SI units) and its poured bulk density.

One file means the same thing here as in a LIGGGHTS script (``gran model hertz tangential
history rolling_friction cdt|epsd2 cohesion sjkr``). Particle–wall values are the pair
properties of this material against the steel of buckets, casing, hood and chute.
No code path looks at ``name``: it only labels records and frames.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from afrlift.validation import require, require_choice, require_known_keys, require_number

_OWNER = "MaterialConfig"


@dataclass(frozen=True)
class MaterialConfig:
    """Particle material and its pair properties with the steel walls.

    Young's modulus is a DEM-soft value (as in DEM practice and the LIGGGHTS comparison case),
    chosen so the Rayleigh step of the smallest sphere (r = 5 mm) is ~3e-4 s.
    """

    name: str = "wood"
    young: float = 5.0e6
    """Young's modulus Y [Pa]."""
    poisson: float = 0.3
    """Poisson ratio nu [-]."""
    density: float = 600.0
    """Particle (solid) density [kg/m^3]."""
    restitution: float = 0.4
    """Particle–particle coefficient of restitution e [-]."""
    friction: float = 0.5
    """Particle–particle sliding friction mu [-]."""
    rolling_friction: float = 0.2
    """Particle–particle rolling friction mu_r [-] (stands in for non-spherical shape)."""
    rolling_model: str = "cdt"
    """``cdt`` or ``epsd2`` (LIGGGHTS rolling_friction models)."""
    cohesion: float = 0.0
    """SJKR cohesion energy density k [J/m^3] particle–particle."""
    wall_restitution: float = 0.4
    """Restitution against steel [-]."""
    wall_friction: float = 0.4
    """Sliding friction against steel [-]."""
    wall_rolling_friction: float = 0.1
    """Rolling friction against steel [-]."""
    wall_cohesion: float = 0.0
    """SJKR cohesion energy density against steel [J/m^3]."""
    bulk_density: float = 360.0
    """Poured bulk density [kg/m^3]: converts the feed velocity to a mass flow and the bucket
    volume to a capacity mass."""

    def __post_init__(self) -> None:
        require(isinstance(self.name, str) and self.name != "", _OWNER, "name", self.name,
                "a non-empty string")
        require_number(_OWNER, "young", self.young, 1e4, 1e12, sentence=False)
        require_number(_OWNER, "poisson", self.poisson, 0.0, 0.5, hi_open=True, sentence=False)
        require_number(_OWNER, "density", self.density, 1.0, 2e4, sentence=False)
        for k in ("restitution", "wall_restitution"):
            require_number(_OWNER, k, getattr(self, k), 0.01, 1.0, sentence=False)
        for k in ("friction", "wall_friction"):
            require_number(_OWNER, k, getattr(self, k), 0.0, 10.0, sentence=False)
        for k in ("rolling_friction", "wall_rolling_friction"):
            require_number(_OWNER, k, getattr(self, k), 0.0, 10.0, sentence=False)
        for k in ("cohesion", "wall_cohesion"):
            require_number(_OWNER, k, getattr(self, k), 0.0, 1e8, sentence=False)
        require_choice(_OWNER, "rolling_model", self.rolling_model, ("cdt", "epsd2"), sentence=False)
        require_number(_OWNER, "bulk_density", self.bulk_density, 0.1, self.density, sentence=False)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "MaterialConfig":
        require_known_keys(_OWNER, d, (f.name for f in fields(cls)))
        return cls(**dict(d))

