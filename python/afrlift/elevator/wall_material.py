"""WallConfig: the steel of the elevator's buckets, casing, hood and chute as a DEM wall material
(its pair properties with the particles are the bulk material's ``wall_*`` values)."""
from __future__ import annotations

from dataclasses import dataclass

from afrlift.validation import require_number

_OWNER = "WallConfig"


@dataclass(frozen=True)
class WallConfig:
    """The steel of buckets, casing, hood and chute. Same soft modulus as the particles so the
    wall contact does not set a smaller time step than the particle contact."""

    young: float = 5.0e6
    """Young's modulus [Pa]."""
    poisson: float = 0.3
    """Poisson ratio [-]."""
    density: float = 7800.0
    """Density [kg/m^3] (enters nothing for a prescribed-motion wall but the type table)."""

    def __post_init__(self) -> None:
        require_number(_OWNER, "young", self.young, 1e4, 1e12, sentence=False)
        require_number(_OWNER, "poisson", self.poisson, 0.0, 0.5, hi_open=True, sentence=False)
        require_number(_OWNER, "density", self.density, 1.0, 2e4, sentence=False)
