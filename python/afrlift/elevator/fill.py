"""Settled bucket fills: a bucket's content poured and settled once, cached, and reused.

Head mode puts into each bucket, as it enters below the head, material that was poured into
the same bucket (upright, as on the up-leg) and left to settle. A fill is determined by the
material, the PSD, the requested mass, the bucket and the seed, and is cached as one ``.npz``
(no pickle) under a key hashed from those, which the file also stores: a fill is read only
for its own key, and an unreadable one is moved aside and settled again. Positions are stored in
the bucket's own frame (a along the belt, n outward, y across) so any bucket at any place can
receive them.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import pathlib
from dataclasses import dataclass

import numpy as np

from afrlift._atomic import atomic_path
from afrlift._cache_files import read_or_missing
from afrlift.elevator import geometry as geo
from afrlift.elevator.bulk_material import MaterialConfig
from afrlift.elevator.wall_material import WallConfig
from afrlift.elevator.psd import PSD
from afrlift.elevator.scene_config import SceneConfig

FILL_VERSION = 1


@dataclass(frozen=True)
class SettledFill:
    """Particles of one settled bucket fill, in the bucket frame (arrays of shape (N,))."""

    a: np.ndarray
    n: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    requested_mass: float
    settle_time: float

    @property
    def total_mass(self) -> float:
        return float(self.mass.sum())

    def __len__(self) -> int:
        return int(self.a.size)

    def save(self, path, key: str = "") -> None:
        """Write the fill to ``path`` atomically; ``key``: the :func:`fill_key` it was made for."""
        meta = json.dumps({"version": FILL_VERSION, "requested_mass": self.requested_mass,
                           "settle_time": self.settle_time, "key": key}).encode()
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.savez(fh, a=self.a, n=self.n, y=self.y, radius=self.radius, mass=self.mass,
                     meta=np.frombuffer(meta, dtype=np.uint8))

    @classmethod
    def load(cls, path, key: str | None = None) -> "SettledFill":
        """Read a fill saved by :meth:`save`; with ``key``, only the fill made for that key."""
        with np.load(path, allow_pickle=False) as d:
            meta = json.loads(d["meta"].tobytes().decode())
            if meta.get("version") != FILL_VERSION:
                raise ValueError(f"settled fill {os.fspath(path)!r} has version "
                                 f"{meta.get('version')!r}, expected {FILL_VERSION}")
            if key is not None and meta.get("key") != key:
                raise ValueError(f"settled fill {os.fspath(path)!r} was made for key "
                                 f"{meta.get('key')!r}, not {key!r}")
            return cls(d["a"], d["n"], d["y"], d["radius"], d["mass"],
                       float(meta["requested_mass"]), float(meta["settle_time"]))


def fill_key(scene: SceneConfig, material: MaterialConfig, psd: PSD, mass: float, seed: int,
             dt: float) -> str:
    """Hash of everything a settled fill depends on."""
    d = {"v": FILL_VERSION, "bucket": [scene.bucket_depth, scene.bucket_projection,
                                       scene.bucket_bottom, scene.front_lip_angle],
         "slice": scene.slice, "width": scene.width, "material": material.to_dict(),
         "psd": psd.to_dict(), "mass_g": round(mass * 1000.0, 1), "seed": seed,
         "dt": round(dt, 12), "air": [scene.air_density, scene.air_viscosity]}
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:24]


def settle_skin(scene: SceneConfig, psd: PSD) -> float:
    """Neighbour skin [m] of the settling run: the core's default, half the smallest radius
    present, capped so that a periodic slice stays twice the contact reach 2 (2 r_max + skin)
    wide (a PSD without the small spheres would otherwise ask for too thick a skin)."""
    present = [r for r, f in zip(psd.radii, psd.fractions) if f > 0.0]
    return max(min(0.5 * min(present), scene.max_skin(max(present))), 1e-6)


def settle_fill(scene: SceneConfig, material: MaterialConfig, psd: PSD, mass: float, seed: int,
                dt: float, threads: int = 1, wall: WallConfig = WallConfig(),
                max_time: float = 1.5, rest_speed: float = 0.02) -> SettledFill:
    """Pour ``mass`` [kg] of material into an upright static bucket and let it settle.

    What overflows the lip falls away: the bucket keeps at most its water-level capacity.
    Settled when every particle is slower than ``rest_speed`` [m/s] (or after ``max_time`` s).
    """
    from afrlift.dem import Simulation
    from afrlift.elevator.scene import add_materials

    prof = geo.BucketProfile.from_scene(scene)
    p, d = prof.projection, prof.depth
    rmax = max(psd.radii)
    width = scene.width
    anchor, tangent, normal = np.zeros(2), np.array([0.0, 1.0]), np.array([-1.0, 0.0])
    box_h = mass / (material.density * 0.22 * (p - 0.01) * width) + 2.2 * rmax
    lo = (-p - 0.6, 0.0 if scene.slice else -0.02, -d / 2 - 0.3)
    hi = (0.6, width if scene.slice else width + 0.02, d / 2 + box_h + 0.1)
    with Simulation(dt=dt, gravity=(0, 0, -9.81), domain=(lo, hi),
                    periodic=(False, scene.slice, False), threads=threads,
                    skin=settle_skin(scene, psd)) as sim:
        pt, wt = add_materials(sim, material, wall)
        if scene.air_density > 0:
            sim.set_air(density=scene.air_density, viscosity=scene.air_viscosity,
                        velocity=(0, 0, 0))
        y0, y1 = (-rmax, width + rmax) if scene.slice else (0.0, width)
        v, tri = geo.bucket_mesh(prof, anchor, tangent, normal, y0, y1, side_plates=not scene.slice)
        sim.add_mesh(v, tri, material=wt)
        sim.add_sink((lo[0] - 1, -1.0, lo[2] - 1), (hi[0] + 1, width + 1.0, -d / 2 - 0.15))
        sim.add_sink((lo[0] - 1, -1.0, lo[2] - 1), (lo[0] + 0.05, width + 1.0, hi[2] + 1))
        sim.add_sink((hi[0] - 0.05, -1.0, lo[2] - 1), (hi[0] + 1, width + 1.0, hi[2] + 1))
        if not scene.slice:  # what spills past a side plate leaves the open sides of the box
            sim.add_sink((lo[0] - 1, -1.0, lo[2] - 1), (hi[0] + 1, -0.005, hi[2] + 1))
            sim.add_sink((lo[0] - 1, width + 0.005, lo[2] - 1), (hi[0] + 1, width + 1.0, hi[2] + 1))
        ins_lo = (-p + 0.004, 0.0 if scene.slice else 0.004, d / 2 + 0.005)
        ins_hi = (-0.004, width if scene.slice else width - 0.004, d / 2 + box_h)
        n_in = sim.insert_box(ins_lo, ins_hi, radii=list(psd.radii),
                              fractions=list(psd.fractions), material=pt, mass=mass,
                              mass_fractions=(psd.basis == "mass"), tag=0, seed=seed)
        if n_in == 0:
            raise RuntimeError(f"settle_fill: no particle could be inserted for {mass} kg")
        chunk = max(1, int(round(0.02 / dt)))
        while True:
            sim.step(chunk)
            at = sim.extract_atoms()
            if at["x"].shape[0] == 0:
                break
            vmax = float(np.sqrt((at["v"] ** 2).sum(axis=1)).max())
            if (sim.time > 0.25 and vmax < rest_speed) or sim.time >= max_time:
                break
        at = sim.extract_atoms()
        a, n = geo.world_to_local(at["x"][:, 0], at["x"][:, 2], anchor, tangent, normal)
        keep = prof.contains(a, n, margin=-0.25 * at["radius"])
        return SettledFill(a[keep], n[keep], at["x"][keep, 1], at["radius"][keep],
                           at["mass"][keep], float(mass), float(sim.time))


def cached_fill(cache_dir, scene: SceneConfig, material: MaterialConfig, psd: PSD, mass: float,
                seed: int, dt: float, threads: int = 1) -> tuple[SettledFill, bool]:
    """The settled fill from ``cache_dir`` if there, else settle, cache and return it.
    Returns (fill, computed) with computed True when a settle was run."""
    key = fill_key(scene, material, psd, mass, seed, dt)
    path = pathlib.Path(cache_dir) / f"fill-{key}.npz"
    fill = read_or_missing(path, lambda p: SettledFill.load(p, key=key), "settled fill")
    if fill is not None:
        return fill, False
    fill = settle_fill(scene, material, psd, mass, seed, dt, threads)
    fill.save(path, key=key)
    return fill, True
