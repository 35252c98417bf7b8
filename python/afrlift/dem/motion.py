"""Prescribed rigid motions of wall meshes: translation, rotation, and riding on a belt."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence, Union

import numpy as np


def _vec3(value, name: str) -> np.ndarray:
    a = np.asarray(value, dtype=float)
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
        if not np.isfinite(self.omega):
            raise ValueError(f"Rotation.omega must be finite, got {self.omega!r}")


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
    ``sweep`` [rad] (positive turns from the plane's u axis toward its w axis)."""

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
    plane (u = x, w = z, through the origin)."""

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
        return np.ascontiguousarray([s.row() for s in self.segments], dtype=float)


@dataclass(frozen=True)
class BeltMotion:
    """A mesh riding on belt ``belt`` (an id from ``Simulation.add_belt``), attached at arc
    length ``s0`` of the path; the mesh is given where it is now and moves rigidly with the
    belt point, turning with the path tangent."""

    belt: int
    s0: float
