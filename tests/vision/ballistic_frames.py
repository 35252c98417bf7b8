"""A STAND-IN source of window frames for the vision tests: analytic free flight of a bucket's
discharge.

The vision tests need frames to render and train on without running the DEM. This module makes
:class:`~afrlift.elevator.frames.WindowFrame` s from a simple, documented physical picture; it
is not the DEM and nothing should treat its numbers as the elevator's. The pipeline feeds real
frames (``RunRecord.frames``).

The picture (scene coordinates: x toward the chute, z up, head pulley centre at the origin,
buckets going clockwise over the top, up-leg at x < 0, down-leg at x > 0):

* belt speed ``v`` on a pulley of radius ``pulley_radius``: angular speed w = v / R;
  the bucket holds material between R and the lip radius R + ``bucket_projection``;
* a particle at radius r leaves the bucket at an angle theta from the top (toward +x) with the
  tangential velocity w r, plus a small random scatter. The release angles start earlier and
  spread less the more centrifugal the regime is (pole distance h = g / w**2 against r):
  theta starts at ~acos(min(1, h / r)) and spreads over a range growing with h / r;
* flight with linear air drag of time constant ``tau`` (per material: light paper feels the
  air, wood barely): x(t) = x0 + v0 tau (1 - e^(-t/tau)), z(t) = z0 - g tau t + (vz0 + g tau) tau
  (1 - e^(-t/tau));
* a falling-back stream: a share of the material (larger at low speed) slides off late with
  little speed and drops down the casing near x = R .. R + projection;
* buckets follow each other every ``pitch / v`` seconds, so several discharges are in flight.

Particle counts come from a bucket fill mass and a PSD (mass fractions over the radii
0.03, 0.015, 0.005 m), with a cap (``max_particles_per_bucket``, 2500) that keeps the size mix and
rendering time bounded.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afrlift.elevator.frames import WindowFrame, WindowGeometry
from afrlift.validation import require_choice, require_number

G = 9.81
SCATTER = 0.06  # velocity scatter at release, as a fraction of the belt speed
SOURCE_VERSION = 3  # bump when what these frames hold changes (dataset caches are keyed by it)
RADII = (0.03, 0.015, 0.005)
MATERIAL_DENSITY = {"wood": 550.0, "paper": 250.0}       # particle density [kg/m^3]
MATERIAL_DRAG_TAU = {"wood": 4.0, "paper": 0.35}          # linear drag time constant [s]


@dataclass(frozen=True)
class BallisticHead:
    """Geometry of the stand-in head and its window (metres)."""

    pulley_radius: float = 0.25
    bucket_projection: float = 0.14
    bucket_width: float = 0.30
    pitch: float = 0.30
    fill_mass: float = 1.2                # kg per bucket
    max_particles_per_bucket: int = 2500
    window_x: tuple[float, float] = (0.08, 0.88)
    window_z: tuple[float, float] = (-0.22, 0.28)
    lip_x: float = 0.58
    lip_z: float = -0.12

    def __post_init__(self) -> None:
        require_number("BallisticHead", "pulley_radius", self.pulley_radius, 0.05, 2.0)
        require_number("BallisticHead", "bucket_projection", self.bucket_projection, 0.01, 1.0)
        require_number("BallisticHead", "pitch", self.pitch, 0.05, 5.0)
        require_number("BallisticHead", "fill_mass", self.fill_mass, 0.001, 100.0)
        require_number("BallisticHead", "max_particles_per_bucket", self.max_particles_per_bucket, 1, 100_000,
                    integer=True)

    @property
    def window(self) -> WindowGeometry:
        x0, x1 = self.window_x
        z0, z1 = self.window_z
        return WindowGeometry(x_min=x0, x_max=x1, z_min=z0, z_max=z1, lip_x=self.lip_x,
                              lip_z=self.lip_z, reward_window=(x0, x1, z0, z1),
                              fallback_region=(x0, self.lip_x, z0, self.lip_z))


def _psd_counts(rng: np.random.Generator, head: BallisticHead, material: str,
                psd: tuple[float, float, float]) -> np.ndarray:
    """Number of particles per radius class in one bucket (mass fractions -> counts), capped."""
    rho = MATERIAL_DENSITY[material]
    masses = np.array([4 / 3 * np.pi * r ** 3 * rho for r in RADII])
    counts = np.asarray(psd) * head.fill_mass / masses
    total = counts.sum()
    if total > head.max_particles_per_bucket:   # keep the mix, cap the number
        counts *= head.max_particles_per_bucket / total
    return rng.poisson(counts)


def discharge_particles(rng: np.random.Generator, head: BallisticHead, speed: float, material: str,
                        psd: tuple[float, float, float]) -> dict[str, np.ndarray]:
    """One bucket's particles at release: radius, release time offset [s] from the bucket
    passing the top, position (x0, z0), velocity (vx0, vz0), depth [m]."""
    counts = _psd_counts(rng, head, material, psd)
    radius = np.repeat(np.array(RADII), counts)
    n = radius.size
    R = head.pulley_radius
    w = speed / R
    h = G / w ** 2                                       # pole distance
    r = R + rng.uniform(0.15, 1.0, n) * head.bucket_projection
    # release angle from the top: centrifugal (h << r) leaves at once, gravity (h > r) late
    start = np.arccos(np.clip(h / r, -1.0, 1.0)) if h < r.max() else np.full(n, 0.0)
    start = np.broadcast_to(start, (n,)) * 0.5 + 0.1
    spread = np.clip(0.7 + 0.4 * h / r, 0.7, 1.6)
    theta = start + rng.beta(1.3, 2.2, n) * spread
    # the falling-back stream: more of it at low speed
    p_fall = float(np.clip(0.06 + 0.25 * (h - 0.3) / 2.0, 0.04, 0.35))
    falls = rng.random(n) < p_fall
    theta[falls] = rng.uniform(1.3, 2.0, falls.sum())
    vt = w * r * np.where(falls, rng.uniform(0.05, 0.25, n), 1.0)
    x0, z0 = r * np.sin(theta), r * np.cos(theta)
    vx0, vz0 = vt * np.cos(theta), -vt * np.sin(theta)
    scatter = SCATTER * speed
    vx0 += rng.normal(0, scatter, n)
    vz0 += rng.normal(0, scatter, n)
    return {"radius": radius, "t_release": theta / w, "x0": x0, "z0": z0, "vx0": vx0, "vz0": vz0,
            "depth": rng.uniform(0.0, head.bucket_width, n) + radius}


def _fly(p: dict[str, np.ndarray], t: np.ndarray, tau: float) -> tuple[np.ndarray, ...]:
    """Positions and velocities after flight time ``t`` [s] with linear drag (time constant tau)."""
    e = np.exp(-t / tau)
    s = -tau * np.expm1(-t / tau)          # tau (1 - e^(-t/tau)), exact also for tau >> t
    x = p["x0"] + p["vx0"] * s
    z = p["z0"] + p["vz0"] * s - G * tau * (t - s)
    vx = p["vx0"] * e
    vz = p["vz0"] * e - G * tau * (-np.expm1(-t / tau))
    return x, z, vx, vz


def ballistic_frames(speed: float, material: str, psd: tuple[float, float, float], *, n_frames: int,
                     seed: int, head: BallisticHead = BallisticHead(), n_buckets_in_flight: int = 6,
                     ) -> list[tuple[WindowFrame, WindowGeometry]]:
    """``n_frames`` stand-in window frames at evenly spaced phases of one bucket period.

    ``speed`` [m/s] in 0.5..2.0 (the article's range, a little margin allowed), ``material`` in
    ``MATERIAL_DENSITY``, ``psd`` mass fractions over ``RADII`` (summing to 1). Returns
    (frame, window) pairs as the dataset builder takes them."""
    require_number("", "speed", speed, 0.3, 3.0)
    require_choice("", "material", material, tuple(MATERIAL_DENSITY))
    require_number("", "n_frames", n_frames, 1, 10_000, integer=True)
    require_number("", "n_buckets_in_flight", n_buckets_in_flight, 1, 20, integer=True)
    psd = tuple(float(v) for v in psd)
    if len(psd) != 3 or min(psd) < 0 or abs(sum(psd) - 1) > 1e-6:
        raise ValueError(f"psd must be 3 non-negative mass fractions summing to 1, got {psd!r}")
    rng = np.random.default_rng(seed)
    period = head.pitch / speed
    buckets = [discharge_particles(rng, head, speed, material, psd) for _ in range(n_buckets_in_flight)]
    geom = head.window
    tau = MATERIAL_DRAG_TAU[material]
    out = []
    for k in range(n_frames):
        phase = (k + 0.5) / n_frames
        t_now = (n_buckets_in_flight - 1 + phase) * period
        parts = {key: [] for key in ("u", "w", "depth", "radius", "vu", "vw")}
        for b, p in enumerate(buckets):
            t_fly = t_now - b * period - p["t_release"]
            ok = t_fly >= 0
            x, z, vx, vz = _fly(p, np.maximum(t_fly, 0.0), tau)
            inside = ok & (x + p["radius"] > geom.x_min) & (x - p["radius"] < geom.x_max) \
                & (z + p["radius"] > geom.z_min) & (z - p["radius"] < geom.z_max)
            u, wv = geom.to_window(x[inside], z[inside])
            for key, val in (("u", u), ("w", wv), ("depth", p["depth"][inside]),
                             ("radius", p["radius"][inside]), ("vu", vx[inside]), ("vw", vz[inside])):
                parts[key].append(val)
        arrays = {key: np.concatenate(v) for key, v in parts.items()}
        out.append((WindowFrame(**arrays, material=material, bucket=n_buckets_in_flight - 1,
                                phase=phase, time=float(t_now)), geom))
    return out


def random_ballistic_frames(n_frames: int, seed: int, *, frames_per_run: int = 6,
                            materials: tuple[str, ...] = ("wood", "paper"),
                            speed_range: tuple[float, float] = (0.5, 2.0),
                            head: BallisticHead = BallisticHead()) -> list[tuple[WindowFrame, WindowGeometry]]:
    """Frames over many runs: speeds uniform in ``speed_range``, materials alternating, PSDs
    from a Dirichlet(1, 1, 1), ``frames_per_run`` phases per run. Deterministic in ``seed``."""
    require_number("", "n_frames", n_frames, 1, 1_000_000, integer=True)
    require_number("", "frames_per_run", frames_per_run, 1, 1000, integer=True)
    rng = np.random.default_rng([seed, 7])
    out: list[tuple[WindowFrame, WindowGeometry]] = []
    run = 0
    while len(out) < n_frames:
        speed = float(rng.uniform(*speed_range))
        material = materials[run % len(materials)]
        psd = tuple(rng.dirichlet((1.0, 1.0, 1.0)))
        out += ballistic_frames(speed, material, psd, n_frames=frames_per_run,
                                seed=int(rng.integers(2 ** 31)), head=head)
        run += 1
    return out[:n_frames]
