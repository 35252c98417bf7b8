"""RunRecord: everything one measurement at one belt speed produced, as plain data.

Saved as a single ``.npz`` (``allow_pickle=False``): numeric arrays as arrays, the rest
(configuration, scalars, frame metadata) as one JSON string. Written atomically.
"""
from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field

import numpy as np

from afrlift._atomic import atomic_path
from afrlift.elevator.frames import WindowFrame, WindowGeometry, coerce_equal_1d

RECORD_VERSION = 1


class RecordError(ValueError):
    """A run record file that is corrupt, incomplete or of another version."""


@dataclass(frozen=True)
class RunRecord:
    """One speed's measurement over N buckets (article Section 2.2.1).

    Per-bucket arrays, shape (N,), in kg: ``inlet_mass`` (m_i: what the bucket carried into the
    head), ``outlet_mass`` (m_o: what of it reached the chute), ``fallback_mass`` (fell back down
    the casing), ``hood_mass`` (hit the hood first). ``frames``: window frames at fixed phases of
    each bucket's discharge. ``config``: the full, JSON-serialisable configuration that made it.
    """

    speed: float
    inlet_mass: np.ndarray
    outlet_mass: np.ndarray
    fallback_mass: np.ndarray
    hood_mass: np.ndarray
    frames: list[WindowFrame]
    window: WindowGeometry
    config: dict
    key: str = ""
    sim_time: float = 0.0
    wall_seconds: float = 0.0
    particle_steps: float = 0.0
    version: int = RECORD_VERSION
    extra: dict = field(default_factory=dict)

    MASSES = ("inlet_mass", "outlet_mass", "fallback_mass", "hood_mass")

    def __post_init__(self) -> None:
        coerce_equal_1d(self, self.MASSES)

    @property
    def m_i(self) -> float:
        """Mean inlet mass per bucket [kg]."""
        return float(np.mean(self.inlet_mass)) if self.inlet_mass.size else 0.0

    @property
    def m_o(self) -> float:
        """Mean outlet mass per bucket [kg]."""
        return float(np.mean(self.outlet_mass)) if self.outlet_mass.size else 0.0

    @property
    def outlet_share(self) -> float:
        total = float(np.sum(self.inlet_mass))
        return float(np.sum(self.outlet_mass)) / total if total > 0 else 0.0

    @property
    def fallback_share(self) -> float:
        total = float(np.sum(self.inlet_mass))
        return float(np.sum(self.fallback_mass)) / total if total > 0 else 0.0

    @property
    def hood_share(self) -> float:
        total = float(np.sum(self.inlet_mass))
        return float(np.sum(self.hood_mass)) / total if total > 0 else 0.0

    # ---- persistence -------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        arrays: dict[str, np.ndarray] = {name: getattr(self, name) for name in self.MASSES}
        frames_meta = []
        for k, f in enumerate(self.frames):
            for name in WindowFrame.ARRAYS:
                arrays[f"frame{k}_{name}"] = getattr(f, name)
            frames_meta.append({"material": f.material, "bucket": f.bucket,
                                "phase": f.phase, "time": f.time})
        meta = {
            "version": self.version, "speed": self.speed, "key": self.key,
            "sim_time": self.sim_time, "wall_seconds": self.wall_seconds,
            "particle_steps": self.particle_steps, "config": self.config,
            "window": self.window.to_dict(), "frames": frames_meta, "extra": self.extra,
        }
        arrays["meta_json"] = np.frombuffer(json.dumps(meta).encode("utf-8"), dtype=np.uint8)
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)

    @classmethod
    def load(cls, path: str | os.PathLike, key: str | None = None) -> "RunRecord":
        """Read a record saved by :meth:`save`. With ``key``, the record must be the one made
        for that key (the key it stores): a record copied or renamed onto another key's file
        raises :class:`RecordError` instead of being served for the wrong request."""
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
        except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
            raise RecordError(f"run record {os.fspath(path)!r} is corrupt or unreadable: {exc}") from exc
        try:
            meta = json.loads(arrays.pop("meta_json").tobytes().decode("utf-8"))
        except (KeyError, ValueError) as exc:
            raise RecordError(f"run record {os.fspath(path)!r} has no valid metadata: {exc}") from exc
        if meta.get("version") != RECORD_VERSION:
            raise RecordError(f"run record {os.fspath(path)!r} has version {meta.get('version')!r}; "
                              f"this afrlift reads version {RECORD_VERSION}")
        if key is not None and meta.get("key") != key:
            raise RecordError(f"run record {os.fspath(path)!r} was made for key {meta.get('key')!r}, "
                              f"not for the requested key {key!r} (copied or moved onto another key)")
        try:
            frames = [WindowFrame(**{name: arrays[f"frame{k}_{name}"] for name in WindowFrame.ARRAYS},
                                  **fm) for k, fm in enumerate(meta["frames"])]
            return cls(speed=float(meta["speed"]), frames=frames,
                       window=WindowGeometry.from_dict(meta["window"]), config=meta["config"],
                       key=meta["key"], sim_time=meta["sim_time"],
                       wall_seconds=meta["wall_seconds"], particle_steps=meta["particle_steps"],
                       extra=meta.get("extra", {}),
                       **{name: arrays[name] for name in cls.MASSES})
        except (KeyError, TypeError) as exc:
            raise RecordError(f"run record {os.fspath(path)!r} is incomplete: missing {exc}") from exc
