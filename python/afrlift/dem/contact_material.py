"""The contact material of one DEM particle or wall type (LIGGGHTS' material properties), and
the time-step limits it sets for a sphere."""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from afrlift.dem._arguments import as_real
from afrlift.dem._library import ffi, lib
from afrlift.dem.errors import error_for

ROLLING_MODELS = ("cdt", "epsd2")


@dataclass(frozen=True)
class Material:
    """A DEM material (SI units).

    young: Young's modulus Y [Pa]; poisson: Poisson ratio nu; density [kg/m^3];
    restitution: coefficient of restitution e in (0, 1]; friction: Coulomb coefficient mu;
    rolling_friction: mu_r of the rolling model; rolling_model: "cdt" or "epsd2";
    cohesion: SJKR cohesion energy density [J/m^3].
    Pair values (e, mu, mu_r, cohesion) default to the mean of the two types' values and can
    be overridden with ``Simulation.set_pair``.
    """

    young: float
    poisson: float
    density: float
    restitution: float = 0.5
    friction: float = 0.5
    rolling_friction: float = 0.0
    rolling_model: str = "cdt"
    cohesion: float = 0.0

    def __post_init__(self) -> None:
        numeric = ("young", "poisson", "density", "restitution", "friction", "rolling_friction",
                   "cohesion")
        for name in numeric:  # numbers first (Python or numpy scalars; a bool is no number)
            value = getattr(self, name)
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
                raise ValueError(f"Material.{name} = {value!r} is invalid: must be a real "
                                 f"number, got {type(value).__name__}")
            object.__setattr__(self, name, float(value))
        checks = {
            "young": (self.young > 0, "> 0 Pa"),
            "poisson": (-1 < self.poisson < 0.5, "in (-1, 0.5)"),
            "density": (self.density > 0, "> 0 kg/m^3"),
            "restitution": (0 < self.restitution <= 1, "in (0, 1]"),
            "friction": (self.friction >= 0, ">= 0"),
            "rolling_friction": (self.rolling_friction >= 0, ">= 0"),
            "cohesion": (self.cohesion >= 0, ">= 0 J/m^3"),
        }
        for name, (ok, allowed) in checks.items():
            value = getattr(self, name)
            if not math.isfinite(value) or not ok:
                raise ValueError(f"Material.{name} = {value!r} is invalid: must be {allowed}")
        if not isinstance(self.rolling_model, str) or self.rolling_model not in ROLLING_MODELS:
            raise ValueError(f"Material.rolling_model = {self.rolling_model!r} is invalid: "
                             f"allowed {ROLLING_MODELS}")


def timestep_limits(material: Material, radius: float, hertz_velocity: float = 2.0) -> dict:
    """Rayleigh and Hertz times [s] of a sphere of ``radius`` [m] and ``material``, the limits
    ``Simulation.step`` checks (the core computes them): a step chosen before a simulation
    exists. Returns {"rayleigh": t_R, "hertz": t_H}."""
    if not isinstance(material, Material):
        raise ValueError(f"material must be an afrlift.dem.Material, got {type(material).__name__}")
    r, h = ffi.new("double *"), ffi.new("double *")
    status = lib.dem_material_timesteps(material.young, material.poisson, material.density,
                                        as_real(radius, "radius"),
                                        as_real(hertz_velocity, "hertz_velocity"), r, h)
    if status != lib.DEM_OK:
        raise error_for(status, ffi.string(lib.dem_last_error(ffi.NULL)).decode())
    return {"rayleigh": float(r[0]), "hertz": float(h[0])}
