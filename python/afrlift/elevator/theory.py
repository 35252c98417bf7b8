"""Discharge theory of a centrifugal bucket elevator, beside the simulation.

Convention: the belt speed v [m/s] is the speed of the belt on the head pulley of radius
R_p [m], so the angular speed is omega = v / R_p [rad/s] and a point of a bucket at radius r
moves at omega r (the lip, at R_p + P, faster than the belt). In the frame turning with the
pulley, a particle feels gravity and the centrifugal force; their resultant passes through
the *pole* on the vertical above the pulley centre at the pole distance

    h = g / omega^2                                          [m]

and the free surface of the bucket's content is a circle about the pole. Regimes (the usual
pole classification): h > R_p + P (pole outside the lip circle) -> gravity discharge;
h < R_p (pole inside the pulley) -> centrifugal; in between -> mixed.

Angles theta are measured at the pulley centre from the top, positive in the direction of
motion (toward the down-leg): theta = -90 deg is the start of the head arc on the up-leg.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from afrlift.elevator.geometry import BucketProfile

G = 9.81


def angular_speed(speed: float, pulley_radius: float) -> float:
    """omega = v / R_p [rad/s]."""
    return speed / pulley_radius


def pole_distance(speed: float, pulley_radius: float, g: float = G) -> float:
    """h = g / omega^2 [m] above the pulley centre."""
    if speed <= 0:
        raise ValueError(f"speed = {speed!r} must be > 0 m/s")
    return g / angular_speed(speed, pulley_radius) ** 2


def discharge_regime(speed: float, pulley_radius: float, projection: float, g: float = G) -> str:
    """``gravity``, ``mixed`` or ``centrifugal`` from the pole distance."""
    h = pole_distance(speed, pulley_radius, g)
    if h > pulley_radius + projection:
        return "gravity"
    if h < pulley_radius:
        return "centrifugal"
    return "mixed"


def free_flight(x0: float, z0: float, vx: float, vz: float, t, g: float = G):
    """Drag-free throw: (x(t), z(t)) [m] at times t [s] after release."""
    t = np.asarray(t, float)
    return x0 + vx * t, z0 + vz * t - 0.5 * g * t * t


def drag_flight(x0, z0, vx, vz, t_end, radius, density, air_density=1.2, viscosity=1.8e-5,
                g=G, dt=1e-4):
    """Throw of a sphere with Schiller–Naumann drag in still air (RK2), as (t, x, z, vx, vz)."""
    m = density * 4.0 / 3.0 * math.pi * radius ** 3
    n = int(math.ceil(t_end / dt)) + 1
    out = np.zeros((n, 5))
    s = np.array([x0, z0, vx, vz], float)

    def deriv(st):
        v = st[2:]
        sp = float(np.hypot(*v))
        re = air_density * sp * 2 * radius / viscosity
        if re <= 1000.0:
            f = 3 * math.pi * viscosity * 2 * radius * (1 + 0.15 * re ** 0.687)
        else:
            f = 0.5 * air_density * 0.44 * math.pi * radius ** 2 * sp
        a = -f * v / m + np.array([0.0, -g])
        return np.concatenate([v, a])

    for i in range(n):
        out[i] = (i * dt, *s)
        k1 = deriv(s)
        s = s + dt * deriv(s + 0.5 * dt * k1)
    return out


def bucket_pose(theta, pulley_radius: float):
    """Anchor point, tangent and outward normal (each (k, 2)) of a bucket on the head arc whose
    back-plate middle is at angle theta [rad]."""
    th = np.atleast_1d(np.asarray(theta, float))
    nrm = np.stack([np.sin(th), np.cos(th)], axis=1)
    tan = np.stack([np.cos(th), -np.sin(th)], axis=1)
    return pulley_radius * nrm, tan, nrm


@dataclass(frozen=True)
class ReleaseCurve:
    """Fraction of the fill still in the bucket against the bucket angle (fluid pole theory)."""

    theta: np.ndarray
    """Bucket angles [rad]."""
    remaining: np.ndarray
    """Fraction of the fill still held [-], non-increasing."""
    spill_x: np.ndarray
    spill_z: np.ndarray
    """Point of the mouth over which material spills [m]."""
    spill_vx: np.ndarray
    spill_vz: np.ndarray
    """Velocity of that point [m/s] (solid-body rotation)."""

    def angle_at(self, released: float) -> float:
        """First bucket angle [rad] at which ``released`` (0..1) of the fill has left."""
        idx = np.nonzero(self.remaining <= 1.0 - released)[0]
        return float(self.theta[idx[0]]) if idx.size else math.nan


def release_curve(profile: BucketProfile, speed: float, pulley_radius: float, fill: float,
                  theta=None, g: float = G, spacing: float = 1e-3) -> ReleaseCurve:
    """How a bucket filled to ``fill`` (0..1 of its struck capacity) empties over the head.

    The content settles away from the pole: held(theta) is the area of the section farther from
    the pole than the farthest point of the mouth; material leaves when held < content.
    """
    if theta is None:
        theta = np.radians(np.arange(-90.0, 180.01, 0.5))
    theta = np.asarray(theta, float)
    h = pole_distance(speed, pulley_radius, g)
    omega = angular_speed(speed, pulley_radius)
    a, n, w = profile.sample(spacing)
    area = a.size * w
    b, c, lip, top = profile.corners
    mouth = np.linspace(lip, top, 41)
    anc, tan, nrm = bucket_pose(theta, pulley_radius)
    x = anc[:, :1] + a[None] * tan[:, :1] + n[None] * nrm[:, :1]
    z = anc[:, 1:] + a[None] * tan[:, 1:] + n[None] * nrm[:, 1:]
    mx = anc[:, :1] + mouth[None, :, 0] * tan[:, :1] + mouth[None, :, 1] * nrm[:, :1]
    mz = anc[:, 1:] + mouth[None, :, 0] * tan[:, 1:] + mouth[None, :, 1] * nrm[:, 1:]
    dm = np.hypot(mx, mz - h)
    k = np.argmax(dm, axis=1)
    rs = dm[np.arange(len(theta)), k]
    held = (np.hypot(x, z - h) >= rs[:, None]).sum(axis=1) * w / area
    remaining = np.minimum.accumulate(np.minimum(held / max(fill, 1e-12), 1.0))
    sx = mx[np.arange(len(theta)), k]
    sz = mz[np.arange(len(theta)), k]
    return ReleaseCurve(theta, remaining, sx, sz, omega * sz, -omega * sx)


def first_release_angle(profile: BucketProfile, speed: float, pulley_radius: float, fill: float,
                        released: float = 0.02, g: float = G) -> float:
    """Bucket angle [rad] at which the first ``released`` fraction of the fill has left."""
    return release_curve(profile, speed, pulley_radius, fill, g=g).angle_at(released)


def lip_release_angle(profile: BucketProfile, speed: float, pulley_radius: float,
                      friction: float = 0.0, g: float = G, theta=None) -> float:
    """Bucket angle [rad from the top] at which material resting at the lip, on the inside of
    the front plate, is first pushed out past the lip.

    At the lip L (radius r_L from the pulley centre) the resultant of gravity and the
    centrifugal force is F = omega^2 L + (0, -g). With u the front plate's direction from its
    foot C to the lip and e its normal pointing out of the bucket, the material presses on the
    plate (F.e > 0) and slides out over the lip once F.u > friction * F.e (Coulomb against the
    plate). The faster the belt, the larger the centrifugal part and the earlier (smaller
    theta) this happens; in the gravity regime F.e turns negative first and the material falls
    back off the plate instead: NaN is returned when no angle in ``theta`` (default the head
    arc, -90..90 deg) satisfies the condition.
    """
    if theta is None:
        theta = np.radians(np.arange(-90.0, 90.01, 0.25))
    theta = np.asarray(theta, float)
    omega = angular_speed(speed, pulley_radius)
    b, c, lip, top = profile.corners
    u = (lip - c) / np.linalg.norm(lip - c)
    e = np.array([-u[1], u[0]])
    if np.dot(e, profile.corners.mean(axis=0) - c) > 0:
        e = -e
    anc, tan, nrm = bucket_pose(theta, pulley_radius)
    lx = anc[:, 0] + lip[0] * tan[:, 0] + lip[1] * nrm[:, 0]
    lz = anc[:, 1] + lip[0] * tan[:, 1] + lip[1] * nrm[:, 1]
    fx, fz = omega ** 2 * lx, omega ** 2 * lz - g
    fa = fx * tan[:, 0] + fz * tan[:, 1]
    fn = fx * nrm[:, 0] + fz * nrm[:, 1]
    along = fa * u[0] + fn * u[1]
    press = fa * e[0] + fn * e[1]
    ok = (press > 0) & (along > friction * press)
    idx = np.nonzero(ok)[0]
    return float(theta[idx[0]]) if idx.size else math.nan
