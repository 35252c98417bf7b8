"""Geometry of the elevator: bucket profile and capacity, belt path, meshes of walls and buckets.

All lengths in metres, in the scene frame of :mod:`afrlift.elevator.scene_config` (x toward
the chute, y across, z up, head pulley centre at the origin). Meshes are returned as
``(vertices (V, 3) float, triangles (T, 3) int)``; surfaces have no thickness.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from afrlift.elevator.frames import WindowGeometry
from afrlift.elevator.scene_config import SceneConfig

Mesh = tuple[np.ndarray, np.ndarray]


# ---- bucket profile ----------------------------------------------------------------------
@dataclass(frozen=True)
class BucketProfile:
    """Cross-section of a bucket in its own frame (a along the belt in the direction of motion,
    n outward from the belt), anchored at the middle of its back plate.

    Corners: back-bottom B = (-D/2, 0), bottom-front C = (-D/2, c), lip L, back-top T = (D/2, 0).
    The front plate rises from C at ``front_lip_angle`` above the horizontal (on the up-leg)
    until it stands ``projection`` out from the belt; the mouth L–T faces up and outward.
    """

    depth: float
    projection: float
    front_lip_angle: float  # degrees above the horizontal on the up-leg
    bottom: float

    @classmethod
    def from_scene(cls, scene: SceneConfig) -> "BucketProfile":
        return cls(scene.bucket_depth, scene.bucket_projection, scene.front_lip_angle,
                   scene.bucket_bottom)

    @property
    def corners(self) -> np.ndarray:
        """(4, 2) array of (a, n) for B, C, L, T [m]."""
        d, p, c = self.depth, self.projection, self.bottom
        a_lip = -d / 2 + (p - c) * math.tan(math.radians(self.front_lip_angle))
        return np.array([[-d / 2, 0.0], [-d / 2, c], [a_lip, p], [d / 2, 0.0]])

    @property
    def area(self) -> float:
        """Cross-section area [m^2] (struck capacity per metre of width)."""
        a, n = self.corners.T
        return 0.5 * abs(float(np.dot(a, np.roll(n, -1)) - np.dot(n, np.roll(a, -1))))

    def capacity(self, width: float) -> float:
        """Struck (brim-full) volume [m^3] of a bucket ``width`` wide."""
        return self.area * width

    def capacity_litres(self, width: float) -> float:
        return 1000.0 * self.capacity(width)

    def contains(self, a: np.ndarray, n: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Boolean mask: points (a, n) inside the cross-section, shrunk by ``margin`` [m]."""
        a = np.asarray(a, float)
        n = np.asarray(n, float)
        inside = np.ones(np.broadcast(a, n).shape, bool)
        cs = self.corners
        for i in range(4):  # convex, counter-clockwise? test against each edge's inward normal
            p, q = cs[i], cs[(i + 1) % 4]
            e = q - p
            inward = np.array([-e[1], e[0]])
            centroid = cs.mean(axis=0)
            if np.dot(inward, centroid - p) < 0:
                inward = -inward
            inward /= np.linalg.norm(inward)
            inside &= (a - p[0]) * inward[0] + (n - p[1]) * inward[1] >= margin
        return inside

    def sample(self, spacing: float = 1e-3) -> tuple[np.ndarray, np.ndarray, float]:
        """Grid points (a, n) inside the section and the area each one stands for [m^2]."""
        cs = self.corners
        a = np.arange(cs[:, 0].min() + spacing / 2, cs[:, 0].max(), spacing)
        n = np.arange(cs[:, 1].min() + spacing / 2, cs[:, 1].max(), spacing)
        aa, nn = np.meshgrid(a, n, indexing="ij")
        m = self.contains(aa, nn)
        return aa[m], nn[m], spacing * spacing


# ---- belt path -----------------------------------------------------------------------------
# The scene only describes the path (afrlift.dem's Line and Arc segments); the DEM core is the
# one implementation of its points, tangents and length, the same code that carries the
# buckets along it.
def belt_path(scene: SceneConfig):
    """The belt's centre line as an :class:`afrlift.dem.BeltPath` in the x–z plane: up the
    up-leg at x = -R_p, clockwise over the head pulley, down at x = +R_p, and round a boot
    pulley (real in full mode, virtual in head mode). Arc length s runs from the bottom of
    the up-leg."""
    from afrlift.dem.motion import Arc, BeltPath, Line

    r = scene.pulley_radius
    low = scene.straight_length
    return BeltPath((
        Line((-r, -low), (-r, 0.0)),
        Arc((0.0, 0.0), r, math.pi, -math.pi),
        Line((r, 0.0), (r, -low)),
        Arc((0.0, -low), r, 0.0, -math.pi),
    ))


def arc_length_at_head(scene: SceneConfig, theta: float) -> float:
    """Arc length s of the point of the head arc at angle theta from the top [rad]
    (theta = -pi/2: start of the arc on the up-leg; +pi/2: its end on the down-leg)."""
    low = scene.straight_length
    return low + (theta + math.pi / 2) * scene.pulley_radius


def frame_at(path, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Anchor points (k, 2), tangents (k, 2) and outward normals (k, 2), as scene (x, z), at
    arc lengths s of ``path`` (an x–z :class:`afrlift.dem.BeltPath`), from the DEM core."""
    p, t, n = path.frames(s)
    xz = [0, 2]
    return p[:, xz], t[:, xz], n[:, xz]


def local_to_world(a, n, anchor, tangent, normal) -> tuple[np.ndarray, np.ndarray]:
    """Bucket-frame (a, n) to scene (x, z) for one anchor/tangent/normal (each (2,))."""
    a = np.asarray(a, float)
    n = np.asarray(n, float)
    x = anchor[0] + a * tangent[0] + n * normal[0]
    z = anchor[1] + a * tangent[1] + n * normal[1]
    return x, z


def world_to_local(x, z, anchor, tangent, normal) -> tuple[np.ndarray, np.ndarray]:
    dx = np.asarray(x, float) - anchor[0]
    dz = np.asarray(z, float) - anchor[1]
    return dx * tangent[0] + dz * tangent[1], dx * normal[0] + dz * normal[1]


# ---- meshes --------------------------------------------------------------------------------
def extrude(polyline_xz: np.ndarray, y0: float, y1: float) -> Mesh:
    """A strip of quads (2 triangles each) sweeping an open x–z polyline from y0 to y1."""
    p = np.asarray(polyline_xz, float)
    k = len(p)
    v = np.zeros((2 * k, 3))
    v[:k, 0], v[:k, 1], v[:k, 2] = p[:, 0], y0, p[:, 1]
    v[k:, 0], v[k:, 1], v[k:, 2] = p[:, 0], y1, p[:, 1]
    tris = []
    for i in range(k - 1):
        tris += [(i, i + 1, k + i + 1), (i, k + i + 1, k + i)]
    return v, np.array(tris, dtype=np.int32)


def merge(*meshes: Mesh) -> Mesh:
    vs, ts, off = [], [], 0
    for v, t in meshes:
        vs.append(v)
        ts.append(t + off)
        off += len(v)
    return np.concatenate(vs), np.concatenate(ts).astype(np.int32)


def cap(polygon_xz: np.ndarray, y: float) -> Mesh:
    """A flat convex polygon at constant y (fan triangulation)."""
    p = np.asarray(polygon_xz, float)
    v = np.column_stack([p[:, 0], np.full(len(p), y), p[:, 1]])
    t = np.array([(0, i, i + 1) for i in range(1, len(p) - 1)], dtype=np.int32)
    return v, t


def bucket_mesh(profile: BucketProfile, anchor, tangent, normal, y0: float, y1: float,
                side_plates: bool) -> Mesh:
    """Back plate, bottom and front plate (T-B-C-L) of one bucket placed at an anchor,
    plus its two side plates for a full-width bucket."""
    b, c, l, t = profile.corners
    line = np.array([t, b, c, l])
    x, z = local_to_world(line[:, 0], line[:, 1], anchor, tangent, normal)
    mesh = extrude(np.column_stack([x, z]), y0, y1)
    if side_plates:
        poly = np.column_stack([x[[1, 2, 3, 0]], z[[1, 2, 3, 0]]])  # B, C, L, T
        mesh = merge(mesh, cap(poly, y0), cap(poly, y1))
    return mesh


def plate_mesh(length: float, anchor, tangent, y0: float, y1: float) -> Mesh:
    """A flat belt plate of ``length`` centred on the anchor along the tangent."""
    a = np.array([-length / 2, length / 2])
    x = anchor[0] + a * tangent[0]
    z = anchor[1] + a * tangent[1]
    return extrude(np.column_stack([x, z]), y0, y1)


# ---- casing, hood, chute -------------------------------------------------------------------
@dataclass(frozen=True)
class HeadLayout:
    """Key coordinates of the head [m], derived from the scene."""

    x_back: float
    """Casing back wall (up-leg side)."""
    x_lip: float
    z_lip: float
    x_front: float
    """Hood front wall (far side of the chute)."""
    z_roof: float
    z_bottom: float
    """Lowest z of the casing walls (just below the fall-back sink)."""
    chute_sink: tuple[float, float, float, float]
    """(x0, x1, z0, z1) of the chute sink."""
    fallback_sink: tuple[float, float, float, float]
    """(x0, x1, z0, z1) of the fall-back sink (the whole casing width)."""
    z_domain_low: float
    z_domain_high: float


def head_layout(scene: SceneConfig) -> HeadLayout:
    r_lip = scene.lip_radius
    x_back, x_lip, x_front, z_roof = scene.x_back, scene.x_lip, scene.x_front, scene.z_roof
    z_lip = scene.lip_height
    z_fb = scene.fallback_level
    z_bottom = z_fb - 0.25
    cs_top = z_lip - scene.chute_sink_drop
    chute_sink = (x_lip, x_front, cs_top - 0.3, cs_top)
    fallback_sink = (x_back, x_lip, z_bottom, z_fb)
    low = scene.straight_length
    z_lo = -(low + r_lip + 0.1)
    return HeadLayout(x_back, x_lip, z_lip, x_front, z_roof, z_bottom, chute_sink, fallback_sink,
                      z_lo, z_roof + 0.1)


def casing_meshes(scene: SceneConfig, y0: float, y1: float) -> dict[str, Mesh]:
    """Static walls: ``casing`` (back wall and down-leg wall up to the lip), ``hood`` (roof and
    front wall down the far side of the chute). In full mode the casing reaches the boot."""
    h = head_layout(scene)
    z_low = h.z_domain_low + 0.05 if scene.mode == "full" else h.z_bottom
    back = extrude(np.array([[h.x_back, z_low], [h.x_back, h.z_roof]]), y0, y1)
    down = extrude(np.array([[h.x_lip, z_low], [h.x_lip, h.z_lip]]), y0, y1)
    hood = extrude(np.array([[h.x_back, h.z_roof], [h.x_front, h.z_roof],
                             [h.x_front, h.chute_sink[2]]]), y0, y1)
    return {"casing": merge(back, down), "hood": hood}


def window_geometry(scene: SceneConfig) -> WindowGeometry:
    """The plexiglass window and, derived from the lip, the reward window and the red
    (fall-back) region: the part of the reward window on the up-leg side of the lip and below it."""
    h = head_layout(scene)
    x0, x1, z0, z1 = scene.window
    rw = (max(x0, h.x_lip - scene.reward_reach), min(x1, h.x_lip + scene.reward_reach),
          max(z0, h.z_lip - scene.reward_height), min(z1, h.z_lip + scene.reward_height))
    fb = (rw[0], h.x_lip, rw[2], h.z_lip)
    return WindowGeometry(x_min=x0, x_max=x1, z_min=z0, z_max=z1, lip_x=h.x_lip, lip_z=h.z_lip,
                          reward_window=rw, fallback_region=fb)
