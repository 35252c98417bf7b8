"""Inserting particles by a size distribution: the call's arguments and what it placed."""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from afrlift.dem._arguments import as_int32, as_integer, as_real, as_uint64, as_vec3, double_ptr
from afrlift.dem._library import lib
from afrlift.dem.errors import DemInsertionError, DemInsertionShortfall

SHORTFALL = ("warn", "raise", "ignore")
"""What an insertion that placed fewer particles than asked for does (``shortfall=``)."""


@dataclass(frozen=True)
class InsertionReport:
    """What one insertion asked for and placed.

    requested, inserted: particle counts; inserted_mass [kg]; capacity: about how many
    particles of the size distribution the region holds at the random-sequential-packing
    limit; stopped: a size class was given up because the region was full for it.
    """

    requested: int
    inserted: int
    inserted_mass: float
    capacity: float
    stopped: bool

    def settle(self, what: str, shortfall: str) -> None:
        """Raise or warn, as ``shortfall`` asks, if fewer particles were placed than asked
        for (the warning names the caller of ``Simulation.insert_box``/``insert_mesh``)."""
        if self.inserted < self.requested and shortfall != "ignore":
            if shortfall == "raise":
                raise DemInsertionError(lib.DEM_ERR_ARGUMENT, self.message(what))
            warnings.warn(self.message(what), DemInsertionShortfall, stacklevel=4)

    def message(self, what: str) -> str:
        return (f"{what} placed {self.inserted} of the {self.requested} particles asked for "
                f"({self.inserted_mass:.6g} kg); the region holds about {self.capacity:.0f} "
                f"particles of this size distribution at the random-packing limit")


def insertion_arguments(radii, fractions, mass, count, mass_fractions, material, tag, v, seed,
                        shortfall):
    """The checked arguments of ``dem_insert_box``/``dem_insert_mesh`` after the region:
    (call arguments, arrays the pointers point into, to be kept alive for the call)."""
    radii = np.ascontiguousarray(np.atleast_1d(np.asarray(radii, dtype=float)))
    fractions = np.ascontiguousarray(np.atleast_1d(np.asarray(fractions, dtype=float)))
    if radii.shape != fractions.shape or radii.ndim != 1:
        raise ValueError(f"radii and fractions must be 1-D of equal length, got {radii.shape} "
                         f"and {fractions.shape}")
    if (mass is None) == (count is None):
        raise ValueError("give exactly one of mass [kg] or count")
    if mass is not None:
        mass = as_real(mass, "mass")
        if not (math.isfinite(mass) and mass > 0):
            raise ValueError(f"mass = {mass!r} kg is invalid: must be a finite mass > 0 kg")
    if count is not None:
        count = as_integer(count, "count")
        if not 0 < count < 2 ** 63:
            raise ValueError(f"count = {count!r} is invalid: must be an integer in 1..2^63-1")
    if shortfall not in SHORTFALL:
        raise ValueError(f"shortfall = {shortfall!r} is invalid: allowed {SHORTFALL}")
    vel = None if v is None else as_vec3(v, "v")
    return (len(radii), double_ptr(radii), double_ptr(fractions), int(bool(mass_fractions)),
            float(mass or 0.0), int(count or 0), as_int32(material, "material"),
            as_int32(tag, "tag"), double_ptr(vel), as_uint64(seed, "seed")), (radii, fractions, vel)
