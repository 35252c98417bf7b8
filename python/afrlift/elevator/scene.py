"""Build the elevator in a DEM :class:`afrlift.dem.Simulation` from the configs.

The scene owns nothing but handles: the belt, the bucket meshes (each on the belt at its
arc length), the static casing and hood meshes, and the sinks. Geometry comes from
:mod:`afrlift.elevator.geometry`; no value is special-cased by material name.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from afrlift.elevator import geometry as geo
from afrlift.elevator.bulk_material import MaterialConfig
from afrlift.elevator.wall_material import WallConfig
from afrlift.elevator.psd import PSD
from afrlift.elevator.scene_config import SceneConfig


def time_step(material: MaterialConfig, psd: PSD, fraction: float) -> float:
    """DEM step [s]: ``fraction`` of the Rayleigh time of the smallest sphere (the core's
    estimate, the one ``Simulation.step`` checks)."""
    from afrlift.dem import Material, timestep_limits

    mat = Material(young=material.young, poisson=material.poisson, density=material.density)
    return fraction * timestep_limits(mat, min(psd.radii))["rayleigh"]


@dataclass
class Scene:
    """Handles of one built elevator."""

    config: SceneConfig
    sim: object
    particle_type: int
    wall_type: int
    belt: int
    path: object
    """The belt path (:class:`afrlift.dem.BeltPath`) the belt runs on."""
    profile: geo.BucketProfile
    layout: geo.HeadLayout
    bucket_meshes: list[int] = field(default_factory=list)
    bucket_s0: list[float] = field(default_factory=list)
    """Arc length of each bucket's anchor when the belt displacement was 0 [m]."""
    walls: dict[str, int] = field(default_factory=dict)
    chute_sink: int = -1
    fallback_sink: int = -1
    extra_sinks: dict[str, int] = field(default_factory=dict)
    y_range: tuple[float, float] = (0.0, 0.0)

    def bucket_anchor(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Bucket k's anchor point now, with the belt's tangent and outward normal there, as
        scene (x, z): where the core's belt motion has carried the bucket mesh."""
        _, p, t, n = self.sim.belt_frame_of_mesh(self.bucket_meshes[k])
        xz = [0, 2]
        return p[xz], t[xz], n[xz]

    def bucket_angle(self, k: int) -> float:
        """Angle from the top of bucket k's anchor about the head pulley centre [rad]."""
        p, _, _ = self.bucket_anchor(k)
        return math.atan2(p[0], p[1])


def domain(scene: SceneConfig, psd: PSD) -> tuple[tuple, tuple]:
    """Simulation box (lo, hi) [m]."""
    h = geo.head_layout(scene)
    rmax = max(psd.radii)
    lo = (h.x_back - 0.05, 0.0 if scene.slice else -0.02, h.z_domain_low)
    hi = (h.x_front + 0.05, scene.width if scene.slice else scene.width + 0.02, h.z_domain_high)
    del rmax
    return lo, hi


def add_materials(sim, material: MaterialConfig, wall: WallConfig) -> tuple[int, int]:
    """Adds the particle material and the wall material to ``sim``, with the particle-wall
    pair coefficients of ``material``; returns (particle type, wall type)."""
    from afrlift.dem import Material

    ptype = sim.add_material(Material(
        young=material.young, poisson=material.poisson, density=material.density,
        restitution=material.restitution, friction=material.friction,
        rolling_friction=material.rolling_friction, rolling_model=material.rolling_model,
        cohesion=material.cohesion))
    wtype = sim.add_material(Material(
        young=wall.young, poisson=wall.poisson, density=wall.density,
        restitution=material.wall_restitution, friction=material.wall_friction,
        rolling_friction=material.wall_rolling_friction, rolling_model=material.rolling_model,
        cohesion=material.wall_cohesion))
    sim.set_pair(ptype, wtype, restitution=material.wall_restitution,
                 friction=material.wall_friction, rolling_friction=material.wall_rolling_friction,
                 cohesion=material.wall_cohesion)
    return ptype, wtype


def build_scene(sim, scene: SceneConfig, material: MaterialConfig, psd: PSD, speed: float,
                wall: WallConfig = WallConfig(), belt_surface: bool = True) -> Scene:
    """Add materials, belt, buckets, walls and sinks for ``scene`` to ``sim`` (belt at ``speed``)."""
    from afrlift.dem import BeltMotion

    ptype, wtype = add_materials(sim, material, wall)
    if scene.air_density > 0:
        sim.set_air(density=scene.air_density, viscosity=scene.air_viscosity, velocity=(0, 0, 0))

    path = geo.belt_path(scene)
    belt = sim.add_belt(path, speed=speed, acceleration=scene.acceleration)

    rmax = max(psd.radii)
    if scene.slice:
        y0, y1 = -rmax, scene.width + rmax
    else:
        y0, y1 = 0.0, scene.width
    profile = geo.BucketProfile.from_scene(scene)
    layout = geo.head_layout(scene)
    out = Scene(scene, sim, ptype, wtype, belt, path, profile, layout, y_range=(y0, y1))

    # buckets every pitch round the loop; bucket 0's anchor at the head entry
    s_entry = entry_arc_length(scene)
    loop = path.length
    n_buckets = int(loop // scene.pitch)
    for k in range(n_buckets):
        s0 = (s_entry - k * scene.pitch) % loop
        p, t, n = geo.frame_at(path, s0)
        v, tri = geo.bucket_mesh(profile, p[0], t[0], n[0], y0, y1, side_plates=not scene.slice)
        m = sim.add_mesh(v, tri, material=wtype, motion=BeltMotion(belt, s0))
        out.bucket_meshes.append(m)
        out.bucket_s0.append(s0)
        if belt_surface:
            gap = scene.pitch - scene.bucket_depth
            n_pl = max(1, math.ceil(gap / scene.belt_plate))
            length = gap / n_pl
            for j in range(n_pl):
                sp = (s0 - scene.bucket_depth / 2 - (j + 0.5) * length) % loop
                pp, tp, _ = geo.frame_at(path, sp)
                v, tri = geo.plate_mesh(length, pp[0], tp[0], y0, y1)
                sim.add_mesh(v, tri, material=wtype, motion=BeltMotion(belt, sp))

    for name, (v, tri) in geo.casing_meshes(scene, y0, y1).items():
        out.walls[name] = sim.add_mesh(v, tri, material=wtype)
    if not scene.slice:
        lo, hi = domain(scene, psd)
        out.walls["front"] = sim.add_plane((0, 0.0, 0), (0, 1, 0), material=wtype)
        out.walls["back"] = sim.add_plane((0, scene.width, 0), (0, -1, 0), material=wtype)

    ylo, yhi = (-1.0, scene.width + 1.0)
    cx0, cx1, cz0, cz1 = layout.chute_sink
    out.chute_sink = sim.add_sink((cx0, ylo, cz0), (cx1, yhi, cz1))
    fx0, fx1, fz0, fz1 = layout.fallback_sink
    if scene.mode == "head":
        out.fallback_sink = sim.add_sink((fx0, ylo, fz0), (fx1, yhi, fz1))
    else:
        # down-leg side at the fall-back level; the up-leg side only at the boot
        out.fallback_sink = sim.add_sink((0.0, ylo, fz0), (fx1, yhi, fz1))
        zb = -scene.straight_length - scene.pulley_radius
        out.extra_sinks["boot"] = sim.add_sink((fx0, ylo, layout.z_domain_low + 0.01),
                                               (fx1, yhi, zb))
    return out


def entry_arc_length(scene: SceneConfig) -> float:
    """Arc length where head-mode buckets receive their fill: ``head_entry`` below the pulley
    centre on the up-leg (the same place full mode weighs m_i)."""
    low = scene.straight_length
    return low - scene.head_entry
