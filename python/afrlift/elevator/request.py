"""MeasurementRequest: everything that determines one run record, and its stable key."""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field, fields

from afrlift.validation import require, require_known_keys, require_number
from afrlift.elevator.infeed import Infeed
from afrlift.elevator.bulk_material import MaterialConfig
from afrlift.elevator.psd import PSD
from afrlift.elevator.scene_config import SceneConfig

CODE_VERSION = "elevator-3"
"""Bump when a change to the scene, the measurement or the DEM changes what a request yields."""


@dataclass(frozen=True)
class DemNumerics:
    """Numerical settings of a measurement (part of the key: they change the result)."""

    dt_fraction: float = 0.2
    """DEM step as a fraction of the Rayleigh time of the smallest sphere [-] (0.15–0.25 is
    usual DEM practice; the core refuses more than 0.3 of min(Rayleigh, Hertz))."""
    threads: int = 1
    """OpenMP threads of the DEM core (1 by default: on a shared, busy machine OpenMP threads
    wait on each other and run slower than one)."""
    probe_interval: float = 0.004
    """Seconds between samples of particle positions for the fate bookkeeping [s]."""
    frames_per_bucket: int = 4
    """Window frames taken at fixed phases of each bucket's discharge."""
    discharge_start: float = -60.0
    """Bucket angle [deg from the top] where the discharge phase 0 is."""
    discharge_end: float = 150.0
    """Bucket angle [deg from the top] where the discharge phase 1 is."""
    flight_margin: float = 0.6
    """Seconds simulated after the last bucket passed the fall-back level [s]."""
    max_time: float = 30.0
    """Hard cap of simulated time [s]."""
    feed_interval: float = 0.05
    """Full mode: seconds between feed batches into a passing bucket [s]."""
    resolved_fraction: float = 0.995
    """Stop once this share of the measured buckets' mass has a fate (outlet or fall-back);
    the rest is reported as residual [-] (1.0: wait for every particle)."""
    skin_fraction: float = 1.0
    """Neighbour-list skin as a fraction of the smallest radius [-] (capped by the slice
    width). Larger: fewer neighbour rebuilds (the moving buckets force them), more pairs."""

    def __post_init__(self) -> None:
        o = "DemNumerics"
        require_number(o, "dt_fraction", self.dt_fraction, 0.005, 0.3, sentence=False)
        require_number(o, "threads", self.threads, 1, 256, integer=True, sentence=False)
        require_number(o, "probe_interval", self.probe_interval, 1e-4, 0.05, sentence=False)
        require_number(o, "frames_per_bucket", self.frames_per_bucket, 0, 100, integer=True, sentence=False)
        require_number(o, "discharge_start", self.discharge_start, -90.0, 180.0, sentence=False)
        require_number(o, "discharge_end", self.discharge_end, self.discharge_start, 270.0, lo_open=True, sentence=False)
        require_number(o, "flight_margin", self.flight_margin, 0.0, 10.0, sentence=False)
        require_number(o, "max_time", self.max_time, 0.1, 1000.0, sentence=False)
        require_number(o, "feed_interval", self.feed_interval, 0.001, 1.0, sentence=False)
        require_number(o, "resolved_fraction", self.resolved_fraction, 0.9, 1.0, sentence=False)
        require_number(o, "skin_fraction", self.skin_fraction, 0.1, 4.0, sentence=False)

    @classmethod
    def from_dict(cls, d: dict) -> "DemNumerics":
        require_known_keys("DemNumerics", d, (f.name for f in fields(cls)))
        return cls(**dict(d))


@dataclass(frozen=True)
class MeasurementRequest:
    """One measurement: a belt speed [m/s] in a scene with a material, PSD and infeed."""

    scene: SceneConfig = field(default_factory=SceneConfig)
    material: MaterialConfig = field(default_factory=MaterialConfig)
    psd: PSD = field(default_factory=PSD)
    infeed: Infeed = field(default_factory=Infeed)
    speed: float = 1.0
    seed: int = 0
    dem: DemNumerics = field(default_factory=DemNumerics)
    """The DEM numerics (config key ``dem``; stored as ``run`` in the request's dict and key,
    which keeps the keys of existing records)."""

    def __post_init__(self) -> None:
        require_number("MeasurementRequest", "speed", self.speed, 0.1, 5.0, sentence=False)
        require_number("MeasurementRequest", "seed", self.seed, 0, 2 ** 31 - 1, integer=True, sentence=False)
        r_max = max(self.psd.radii)
        require(not self.scene.slice or 4.0 * r_max + 0.01 <= self.scene.width, "SceneConfig",
                "slice_width", self.scene.slice_width,
                f">= {4 * r_max + 0.01} m (a slice too narrow for spheres of radius {r_max} m)")

    def to_dict(self) -> dict:
        return {"scene": self.scene.to_dict(), "material": self.material.to_dict(),
                "psd": self.psd.to_dict(), "infeed": self.infeed.to_dict(),
                "speed": float(self.speed), "seed": int(self.seed), "run": asdict(self.dem)}

    @classmethod
    def from_dict(cls, d: dict) -> "MeasurementRequest":
        return cls(scene=SceneConfig.from_dict(d["scene"]),
                   material=MaterialConfig.from_dict(d["material"]), psd=PSD.from_dict(d["psd"]),
                   infeed=Infeed.from_dict(d["infeed"]), speed=float(d["speed"]),
                   seed=int(d["seed"]), dem=DemNumerics.from_dict(d.get("run", {})))

    def with_speed(self, speed: float) -> "MeasurementRequest":
        import dataclasses
        return dataclasses.replace(self, speed=float(speed))

    def key(self) -> str:
        """Stable hash of the request and the code version (hex, 32 characters)."""
        from afrlift import __version__
        request = self.to_dict()
        request["run"].pop("threads")  # the core gives the same bits for 1 to 8 threads
        payload = {"request": request, "code": CODE_VERSION, "afrlift": __version__}
        text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]
