"""What the camera behind the plexiglass window sees: particles in the window at one instant.

Window coordinates: ``u`` runs horizontally toward the discharge chute (the scene's +x),
``w`` runs up (the scene's +z), both in metres from the window's lower-left corner;
``depth`` is the distance from the glass into the casing (the scene's y, measured from the
front wall), so the nearest particle is drawn last.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def coerce_equal_1d(obj, names: tuple[str, ...]) -> None:
    """Turn the fields ``names`` of a frozen dataclass into float arrays, checking that all are
    1-D of the first one's shape (the error names the field and both shapes)."""
    shape = np.asarray(getattr(obj, names[0])).shape
    for name in names:
        a = np.asarray(getattr(obj, name), dtype=float)
        if a.ndim != 1 or a.shape != shape:
            raise ValueError(f"{type(obj).__name__}.{name} must have shape {shape}, got {a.shape}")
        object.__setattr__(obj, name, a)


@dataclass(frozen=True)
class WindowGeometry:
    """The window and the regions the reward looks at, in scene coordinates (metres).

    ``x_min..x_max`` and ``z_min..z_max`` bound the plexiglass rectangle in the x-z plane.
    ``reward_window`` is the sub-rectangle (x0, x1, z0, z1) of the discharge the reward counts
    in; ``fallback_region`` is the (x0, x1, z0, z1) part of it from which material falls back
    down the casing (the article's red region: on the up-leg side of the chute lip, below it).
    """

    x_min: float
    x_max: float
    z_min: float
    z_max: float
    lip_x: float
    lip_z: float
    reward_window: tuple[float, float, float, float]
    fallback_region: tuple[float, float, float, float]

    @property
    def width(self) -> float:
        return self.x_max - self.x_min

    @property
    def height(self) -> float:
        return self.z_max - self.z_min

    def to_window(self, x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Scene (x, z) to window (u, w) coordinates."""
        return np.asarray(x) - self.x_min, np.asarray(z) - self.z_min

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}

    @classmethod
    def from_dict(cls, d: dict) -> "WindowGeometry":
        d = dict(d)
        d["reward_window"] = tuple(float(v) for v in d["reward_window"])
        d["fallback_region"] = tuple(float(v) for v in d["fallback_region"])
        return cls(**d)


@dataclass(frozen=True)
class WindowFrame:
    """Particles inside the window at one instant (all arrays of shape (N,)).

    ``u``, ``w``: window coordinates of the centres [m]; ``depth``: distance from the glass [m];
    ``radius`` [m]; ``vu``, ``vw``: in-plane velocity [m/s] (motion blur);
    ``material``: material name of the run (one per frame); ``bucket``: index of the bucket
    being discharged; ``phase``: fraction of that bucket's discharge (0..1) the frame is at;
    ``time``: simulated time [s].
    """

    u: np.ndarray
    w: np.ndarray
    depth: np.ndarray
    radius: np.ndarray
    vu: np.ndarray
    vw: np.ndarray
    material: str
    bucket: int
    phase: float
    time: float

    ARRAYS = ("u", "w", "depth", "radius", "vu", "vw")

    def __post_init__(self) -> None:
        coerce_equal_1d(self, self.ARRAYS)

    def __len__(self) -> int:
        return int(self.u.shape[0])
