"""Prescribed rigid motions of wall meshes: translation, rotation, and riding on a belt."""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Sequence, Union

import numpy as np


def _vec3(value, name: str) -> np.ndarray:
    raw = np.asarray(value, dtype=object) if isinstance(value, (list, tuple)) else np.asarray(value)
    if raw.dtype == bool or (raw.dtype == object and any(
            isinstance(v, (bool, np.bool_)) for v in raw.ravel())):
        raise ValueError(f"{name} must be 3 finite numbers, got booleans: {value!r}")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}") from None
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    return a


@dataclass(frozen=True)
class Translation:
    """Constant velocity [m/s]."""

    velocity: Sequence[float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "velocity", _vec3(self.velocity, "Translation.velocity"))


@dataclass(frozen=True)
class Rotation:
    """Rotation about the axis through ``origin`` at ``omega`` [rad/s] (right-hand rule)."""

    origin: Sequence[float]
    axis: Sequence[float]
    omega: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "origin", _vec3(self.origin, "Rotation.origin"))
        axis = _vec3(self.axis, "Rotation.axis")
        if not np.linalg.norm(axis) > 0:
            raise ValueError("Rotation.axis must be non-zero")
        object.__setattr__(self, "axis", axis)
        if (isinstance(self.omega, (bool, np.bool_)) or not isinstance(self.omega, numbers.Real)
                or not math.isfinite(self.omega)):
            raise ValueError(f"Rotation.omega must be a finite number [rad/s], got {self.omega!r}")


@dataclass(frozen=True)
class Line:
    """A straight belt segment from ``start`` to ``end`` (plane coordinates, metres)."""

    start: Sequence[float]
    end: Sequence[float]

    def row(self) -> list[float]:
        return [0.0, float(self.start[0]), float(self.start[1]), float(self.end[0]),
                float(self.end[1]), 0.0]


@dataclass(frozen=True)
class Arc:
    """A circular belt segment: ``center``, ``radius``, start angle ``start`` [rad] and signed
    ``sweep`` [rad] (positive turns from the plane's u axis toward its w axis); the point at
    angle phi is center + radius (cos phi, sin phi)."""

    center: Sequence[float]
    radius: float
    start: float
    sweep: float

    def row(self) -> list[float]:
        return [1.0, float(self.center[0]), float(self.center[1]), float(self.radius),
                float(self.start), float(self.sweep)]


@dataclass(frozen=True)
class BeltPath:
    """A closed path of lines and arcs in a plane. By default the plane is the scene's x-z
    plane (u = x, w = z, through the origin).

    This is only the description; the DEM core is the one implementation of the path: its
    length and its points come from the core (``length``, ``frames``), the same code that
    moves the meshes riding a belt on it.
    """

    segments: Sequence[Union[Line, Arc]]
    origin: Sequence[float] = (0.0, 0.0, 0.0)
    u_axis: Sequence[float] = (1.0, 0.0, 0.0)
    w_axis: Sequence[float] = (0.0, 0.0, 1.0)

    def rows(self) -> np.ndarray:
        if len(self.segments) == 0:
            raise ValueError("BeltPath.segments must hold at least one Line or Arc")
        for k, s in enumerate(self.segments):
            if not isinstance(s, (Line, Arc)):
                raise ValueError(f"BeltPath.segments[{k}] is {type(s).__name__}; allowed Line, Arc")
        try:
            rows = np.ascontiguousarray([s.row() for s in self.segments], dtype=float)
        except (TypeError, IndexError, ValueError) as e:
            raise ValueError(f"BeltPath.segments hold a value that is not a number: {e}") from None
        return rows

    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return (_vec3(self.origin, "BeltPath.origin"), _vec3(self.u_axis, "BeltPath.u_axis"),
                _vec3(self.w_axis, "BeltPath.w_axis"))

    @property
    def length(self) -> float:
        """Length of the closed path [m] (from the core)."""
        return self._eval(np.zeros(0))[3]

    def frames(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points (k, 3), unit tangents (k, 3) and in-plane normals (k, 3) at the arc lengths
        ``s`` (scalar or (k,), taken modulo the length), from the core. The normal is the
        plane normal u x w crossed with the tangent: left of the direction of travel."""
        p, t, n, _ = self._eval(np.atleast_1d(np.asarray(s, dtype=float)))
        return p, t, n

    def _eval(self, s: np.ndarray):
        from afrlift.dem._library import ffi, lib
        if s.ndim != 1:
            raise ValueError(f"s must be a scalar or 1-D, got shape {s.shape}")
        rows = self.rows()
        origin, u, w = self.axes()
        s = np.ascontiguousarray(s, dtype=np.float64)
        k = s.shape[0]
        p, t, n = (np.zeros((k, 3)) for _ in range(3))
        length = ffi.new("double *")
        buf = lambda a: ffi.from_buffer("double[]", a)  # noqa: E731
        status = lib.dem_belt_path_eval(rows.shape[0], buf(rows), buf(origin), buf(u), buf(w), k,
                                        buf(s) if k else ffi.NULL, buf(p) if k else ffi.NULL,
                                        buf(t) if k else ffi.NULL, buf(n) if k else ffi.NULL,
                                        length)
        if status != lib.DEM_OK:
            from afrlift.dem.errors import DemArgumentError, DemError
            cls = DemArgumentError if status == lib.DEM_ERR_ARGUMENT else DemError
            raise cls(status, ffi.string(lib.dem_last_error(ffi.NULL)).decode())
        return p, t, n, float(length[0])


@dataclass(frozen=True)
class BeltMotion:
    """A mesh riding on belt ``belt`` (an id from ``Simulation.add_belt``), attached at arc
    length ``s0`` of the path; the mesh is given where it is now and moves rigidly with the
    belt point, turning with the path tangent."""

    belt: int
    s0: float
