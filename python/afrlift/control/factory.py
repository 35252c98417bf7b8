"""The registered environment with nothing to wire: a laptop elevator behind the outcome store.

``gymnasium.make("afrlift/BucketElevator-v0")`` with no arguments gives the wood case of the
article (Table 4, case 1) on the laptop elevator (the periodic head slice of ``scene=elevator
scale=laptop``: one bucket measured per state), served by the outcome store in the default cache
(``$AFRLIFT_CACHE``, else ``.cache/afrlift``, as the Hydra app) and scored on the compositor's
ground-truth masks. Keyword arguments choose the rest::

    env = gymnasium.make("afrlift/BucketElevator-v0", material="paper", psd=(0.43, 0.05, 0.52),
                         infeed=0.5, cache_dir="/data/afrlift", segmenter="runs/unet/best.pt")

    from afrlift.control import BucketElevatorConfig, make_env
    env = make_env(BucketElevatorConfig(material="paper"))       # the same, from a typed config

A state not yet in the store is simulated once (one DEM measurement) and read from disk after
that, by every process: ``gymnasium.vector.AsyncVectorEnv`` of environments
made by id shares one store, which locks each record while it is written.

The wiring used by A3C (``measure``, ``masks``, ``contexts``) is still accepted as keywords, and
then used as given.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace

import numpy as np

from afrlift.control.context import PSD_RADII, DiscreteContexts, ElevatorContext
from afrlift.control.env import BucketElevatorEnv, EnvConfig
from afrlift.elevator import DemNumerics, MaterialConfig, SceneConfig, StoreMeasure
from afrlift.vision.record_frames import RecordMasks, RenderSpec

MATERIAL_PRESETS: dict[str, MaterialConfig] = {
    "wood": MaterialConfig(),
    "paper": MaterialConfig(name="paper", young=6.7e5, poisson=0.3, density=80.0,
                            restitution=0.25, friction=0.6, rolling_friction=0.3,
                            rolling_model="cdt", cohesion=300.0, wall_restitution=0.25,
                            wall_friction=0.5, wall_rolling_friction=0.15, wall_cohesion=100.0,
                            bulk_density=48.0),
}
"""The materials of ``conf/material/{wood,paper}.yaml`` (a test holds them equal)."""

TABLE4_PSD: dict[str, tuple[float, float, float]] = {"wood": (0.21, 0.17, 0.62),
                                                     "paper": (0.43, 0.05, 0.52)}
"""Table 4's PSD of each material (mass fractions over 3, 1.5, 0.5 cm): ``conf/psd/*_case``."""

MASK_SOURCES = ("truth", "segmenter")


def default_cache_dir() -> str:
    """``$AFRLIFT_CACHE``, else ``.cache/afrlift`` (relative to the working directory)."""
    return os.environ.get("AFRLIFT_CACHE") or ".cache/afrlift"


@dataclass(frozen=True)
class BucketElevatorConfig:
    """Everything the registered environment is made of; validated when built."""

    material: str = "wood"
    """Material name: a key of :data:`MATERIAL_PRESETS` unless ``material_config`` is given."""
    psd: tuple[float, float, float] | None = None
    """Mass fractions over the radii 0.03, 0.015, 0.005 m (None: Table 4's for the material)."""
    infeed: float = 0.5
    """Feed velocity [m/s] (article: 0.5)."""
    cache_dir: str | None = None
    """Cache root (None: :func:`default_cache_dir`); the store is ``<cache_dir>/outcomes``."""
    store_dir: str | None = None
    """Outcome store directory (None: ``<cache_dir>/outcomes``, the app's ``paths.store_dir``)."""
    mask_source: str | None = None
    """'truth' (the compositor's masks) or 'segmenter' (None: 'segmenter' when a checkpoint is
    given, else 'truth')."""
    segmenter: str | None = None
    """Checkpoint (``best.pt``) of a trained segmentation network."""
    material_config: MaterialConfig | None = None
    """Contact parameters (None: the preset of ``material``)."""
    scene: SceneConfig = field(default_factory=lambda: SceneConfig(buckets_measured=1))
    """Elevator geometry (default: the laptop slice, one bucket measured per state)."""
    dem: DemNumerics = field(default_factory=DemNumerics)
    """Numerics of one measurement."""
    seed: int = 0
    """Seed of the measurements (part of every record's key)."""
    image_size: tuple[int, int] = (304, 160)
    """Camera image (height, width) [px] the masks are drawn at (laptop: 304 x 160)."""
    sprites_per_material: int = 150
    """Procedural sprites per material that draw the particles (laptop: 150)."""
    env: EnvConfig = field(default_factory=EnvConfig)
    """Actions, speed range and grid, episode length, Eq. (1) constants."""

    def __post_init__(self) -> None:
        if self.material_config is None and self.material not in MATERIAL_PRESETS:
            raise ValueError(f"BucketElevatorConfig.material = {self.material!r}: allowed "
                             f"{sorted(MATERIAL_PRESETS)}, or give material_config")
        if self.material_config is not None and not isinstance(self.material_config, MaterialConfig):
            raise ValueError(f"BucketElevatorConfig.material_config must be a MaterialConfig, got "
                             f"{self.material_config!r}")
        psd = self.psd if self.psd is not None else TABLE4_PSD.get(self.material, (1/3, 1/3, 1/3))
        object.__setattr__(self, "psd", tuple(float(p) for p in psd))
        if not math.isfinite(self.infeed) or not 0.0 < self.infeed <= 10.0:
            raise ValueError(f"BucketElevatorConfig.infeed = {self.infeed!r} m/s is outside "
                             f"(0, 10]")
        source = self.mask_source or ("segmenter" if self.segmenter else "truth")
        if source not in MASK_SOURCES:
            raise ValueError(f"BucketElevatorConfig.mask_source = {self.mask_source!r}; "
                             f"allowed: {MASK_SOURCES}")
        if source == "segmenter" and not self.segmenter:
            raise ValueError("BucketElevatorConfig.mask_source = 'segmenter' needs segmenter = "
                             "the path of a trained checkpoint (best.pt)")
        if self.segmenter and not os.path.isfile(self.segmenter):
            raise ValueError(f"BucketElevatorConfig.segmenter = {self.segmenter!r} is not a file")
        object.__setattr__(self, "mask_source", source)
        h, w = (int(v) for v in self.image_size)
        if not (8 <= h <= 8192 and 8 <= w <= 8192):
            raise ValueError(f"BucketElevatorConfig.image_size = {self.image_size!r} must be "
                             f"(height, width) in [8, 8192] px")
        object.__setattr__(self, "image_size", (h, w))
        if not isinstance(self.sprites_per_material, int) or self.sprites_per_material < 1:
            raise ValueError(f"BucketElevatorConfig.sprites_per_material = "
                             f"{self.sprites_per_material!r} must be an integer >= 1")
        for name, cls in (("scene", SceneConfig), ("dem", DemNumerics), ("env", EnvConfig)):
            if not isinstance(getattr(self, name), cls):
                raise ValueError(f"BucketElevatorConfig.{name} must be a {cls.__name__}, got "
                                 f"{getattr(self, name)!r}")
        if self.env.materials.count(self.material) != 1:
            raise ValueError(f"BucketElevatorConfig.material = {self.material!r} is not one of "
                             f"env.materials {self.env.materials}")
        # The context checks the PSD (three fractions summing to 1).
        ElevatorContext(self.material, self.psd, self.infeed)

    @property
    def context(self) -> ElevatorContext:
        return ElevatorContext(self.material, self.psd, self.infeed)

    @property
    def root(self) -> str:
        return self.cache_dir or default_cache_dir()


def make_env(config: BucketElevatorConfig | None = None) -> BucketElevatorEnv:
    """The environment of ``config`` (default: :class:`BucketElevatorConfig()`)."""
    c = config if config is not None else BucketElevatorConfig()
    if not isinstance(c, BucketElevatorConfig):
        raise ValueError(f"config must be a BucketElevatorConfig, got {c!r}")
    root = c.root
    material = c.material_config or MATERIAL_PRESETS[c.material]
    if material.name != c.material:
        material = replace(material, name=c.material)
    measure = StoreMeasure(store_root=c.store_dir or os.path.join(root, "outcomes"),
                           scene=c.scene, materials=((c.material, material),), radii=PSD_RADII,
                           dem=c.dem, seed=c.seed)
    render = RenderSpec(width=c.image_size[1], height=c.image_size[0],
                        sprites_per_material=c.sprites_per_material, sprite_seed=c.seed,
                        sprite_cache=os.path.join(root, "vision", "sprites"), seed=c.seed)
    masks = RecordMasks(source=c.mask_source, render=render,
                        cache_dir=os.path.join(root, "masks"),
                        checkpoint=c.segmenter or "")
    return BucketElevatorEnv(measure, masks, DiscreteContexts((c.context,)), c.env)


def make_bucket_elevator(*, measure=None, masks=None, contexts=None, config: EnvConfig | None = None,
                         render_mode: str | None = None, **kwargs) -> BucketElevatorEnv:
    """Entry point of ``afrlift/BucketElevator-v0``.

    With ``measure``, ``masks`` and ``contexts`` (the wiring A3C's workers pass) the environment
    is built from them and ``config`` (an :class:`EnvConfig`). Otherwise every keyword is a field
    of :class:`BucketElevatorConfig` (``config`` is its ``env``)."""
    if render_mode is not None:
        raise ValueError(f"render_mode = {render_mode!r}: this environment does not render; "
                         f"allowed: None")
    wired = [k for k, v in (("measure", measure), ("masks", masks), ("contexts", contexts))
             if v is not None]
    if wired:
        if len(wired) != 3 or kwargs:
            raise ValueError(f"give measure, masks and contexts together (got {wired}) and no "
                             f"BucketElevatorConfig fields (got {sorted(kwargs)})")
        return BucketElevatorEnv(measure, masks, contexts, config)
    if config is not None:
        kwargs["env"] = config
    if "psd" in kwargs and kwargs["psd"] is not None:
        kwargs["psd"] = tuple(kwargs["psd"])
    if "image_size" in kwargs:
        kwargs["image_size"] = tuple(kwargs["image_size"])
    for key in ("cache_dir", "store_dir", "segmenter"):
        if kwargs.get(key) is not None:
            kwargs[key] = os.fspath(kwargs[key])
    try:
        cfg = BucketElevatorConfig(**kwargs)
    except TypeError as exc:
        raise ValueError(f"unknown keyword for afrlift/BucketElevator-v0: {exc}; allowed: "
                         f"measure, masks, contexts, config, render_mode and the fields of "
                         f"BucketElevatorConfig") from None
    return make_env(cfg)
