"""Structured-config schemas of the Hydra app, registered in Hydra's ConfigStore.

The library's frozen dataclasses (``SceneConfig``, ``MaterialConfig``, ``PSD``, ``Infeed``,
``RunConfig``, ``RewardConfig``, ``TrainConfig``, ``A3CConfig``, ``EnvConfig``) are the truth:
their schemas here are *derived* from them (field names, types, defaults), so a field added to
the library appears in the config without a second copy to keep in sync. OmegaConf checks
names and types when the YAML is merged onto the schema (an unknown key or ``speed_grid=abc``
fails at composition); the library dataclasses check ranges when :mod:`orchestrator.build`
turns the config into them, and every error names the config key, the value and the range.

Sections the orchestrator owns (contexts, fill, vision data, evaluation, sweep, paths) are
written out below, one docstring per field.
"""
from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import MISSING, dataclass, field
from typing import Any, Dict, List, Optional

from hydra.core.config_store import ConfigStore

from afrlift.control.a3c import A3CConfig
from afrlift.control.env import EnvConfig
from afrlift.elevator import PSD, Infeed, MaterialConfig, RunConfig, SceneConfig
from afrlift.reward import RewardConfig
from afrlift.vision import TrainConfig
from orchestrator.monitor import MonitorSchema

STAGES = ("fill", "dataset", "segmenter", "a3c", "evaluate", "sweep", "report", "monitor")
"""Stages in the order ``run`` calls them; ``stages`` in the config picks a subset."""


def _omega_type(t):
    """The OmegaConf-supported annotation for a library annotation (tuples become lists)."""
    origin = typing.get_origin(t)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(t) if a is not type(None)]
        inner = _omega_type(args[0]) if len(args) == 1 else Any
        return Optional[inner]
    if origin is tuple:
        args = [a for a in typing.get_args(t) if a is not Ellipsis]
        elem = args[0] if args and all(a == args[0] for a in args) else Any
        return List[_omega_type(elem)]
    if t is dict or origin is dict:
        return Dict[str, Any]
    if t in (int, float, bool, str):
        return t
    return Any


def _plain(v):
    return [_plain(x) for x in v] if isinstance(v, (tuple, list)) else v


def derive_schema(cls, name: str, exclude: tuple[str, ...] = ()) -> type:
    """A mutable dataclass with the fields, OmegaConf types and defaults of library ``cls``."""
    hints = typing.get_type_hints(cls)
    specs = []
    for f in dataclasses.fields(cls):
        if f.name in exclude:
            continue
        default = f.default if f.default is not MISSING else (
            f.default_factory() if f.default_factory is not MISSING else MISSING)
        default = _plain(default)
        if isinstance(default, (list, dict)):
            specs.append((f.name, _omega_type(hints[f.name]),
                          field(default_factory=lambda d=default: type(d)(d))))
        else:
            specs.append((f.name, _omega_type(hints[f.name]), field(default=default)))
    schema = dataclasses.make_dataclass(name, specs)
    schema.__module__ = __name__
    schema.__doc__ = f"Schema of {cls.__module__}.{cls.__qualname__} (derived; see its docstrings)."
    globals()[name] = schema
    return schema


SceneSchema = derive_schema(SceneConfig, "SceneSchema")
MaterialSchema = derive_schema(MaterialConfig, "MaterialSchema")
PSDSchema = derive_schema(PSD, "PSDSchema")
InfeedSchema = derive_schema(Infeed, "InfeedSchema")
DemRunSchema = derive_schema(RunConfig, "DemRunSchema")
RewardSchema = derive_schema(RewardConfig, "RewardSchema")
TrainSchema = derive_schema(TrainConfig, "TrainSchema")
A3CSchema = derive_schema(A3CConfig, "A3CSchema")
EnvSchema = derive_schema(EnvConfig, "EnvSchema", exclude=("reward",))


@dataclass
class DataSchema:
    """Synthetic segmentation data rendered from the outcome store's window frames (Alg. 2)."""

    width: int = 160
    """Image width [px] (article: 496; ours: square pixels over the scene's window)."""
    height: int = 304
    """Image height [px] (article: 320)."""
    train_images: int = 480
    """Training images (article Table 1: 3380); frames are cycled with new draws of sprites and
    style when there are fewer frames than images."""
    test_images: int = 120
    """Test images (article Table 1: 820), from records held out of training."""
    shifted_images: int = 120
    """Images of the shifted set (unseen sprites, backgrounds, light, blur): stands in for the
    article's real photographs (Fig. 19)."""
    test_record_fraction: float = 0.2
    """Fraction of the records whose frames make the test set (split by record, not by frame)."""
    sprites_per_material: int = 300
    """Procedural sprites per material (Algorithm 1 on generated photos)."""
    shifted_sprites: int = 100
    """Procedural sprites per material of the shifted set (other seed)."""
    photos: Dict[str, str] = field(default_factory=dict)
    """Your own particle photos: {material: folder}; empty = procedural photos."""
    seed: int = 0
    """Seed of the sprite bank, the split and every render."""


@dataclass
class VisionSchema:
    data: DataSchema = field(default_factory=DataSchema)
    train: TrainSchema = field(default_factory=TrainSchema)
    mask_source: str = "segmenter"
    """Masks the reward sees: 'segmenter' (the trained network on rendered frames, the article)
    or 'truth' (the compositor's ground-truth masks)."""
    samples: int = 3
    """Test images shown in the report's Fig. 18."""
    model_width: Optional[int] = None
    """Network width set by the scale (None: ``train.model_kwargs`` as given). UNET: its
    ``width`` (article: 64). TransUNET: 64 or more = the article's size (``model_kwargs`` {}),
    less = CNN widths (w, 2w, 4w) with an 8w embedding."""
    unet_widths: Optional[List[int]] = None
    """UNET channels per level set by the scale (None: ``model_width`` doubling per level, the
    article's shape). The laptop's [8, 8, 16, 32] keeps the full-resolution level at 8 channels
    and thins the deep ones, for <= 30 ms a frame on one core (docs/vision.md)."""
    unet_patch_size: int = 1
    """UNET patchify stem set by the scale: 1 = the article's net; 2 = a stride-2 stem and
    output so the blocks run on a quarter of the pixels (for a camera of twice the resolution
    at the same cost; the image and the crops must then be multiples of 2 * 2**depth)."""
    crop_size: Optional[List[int]] = None
    """Training crops [height, width] set by the scale, for the models that can train on crops
    (UNET: ``train.crop_size``); TransUNET's positional encoding fixes its input size, so it
    trains on whole frames whatever this says. None: ``train.crop_size`` as given."""


@dataclass
class ContextsSchema:
    """Operating contexts the agent trains on (material, PSD, infeed rate)."""

    kind: str = "discrete"
    """'discrete': every material x every PSD below; 'dirichlet': PSDs drawn from a flat
    Dirichlet on a 1 % grid (article-like, full scale)."""
    materials: List[str] = field(default_factory=lambda: ["wood"])
    """Material names (keys of ``materials``)."""
    psds: List[List[float]] = field(default_factory=list)
    """Discrete PSDs (mass fractions over the psd radii); empty = the ``psd`` group's."""
    alpha: List[float] = field(default_factory=lambda: [1.0, 1.0, 1.0])
    """Dirichlet concentration."""
    resolution: float = 0.01
    """Dirichlet PSDs are rounded to this."""
    hold_out_table4: bool = True
    """Dirichlet: keep PSDs within min_distance of Table 4's out of training."""
    min_distance: float = 0.05
    """Largest fraction difference that counts as 'another' PSD."""
    infeed_rate: float = 0.5
    """Feed velocity [m/s] (article: 0.5)."""


@dataclass
class RLSchema:
    a3c: A3CSchema = field(default_factory=A3CSchema)
    env: EnvSchema = field(default_factory=EnvSchema)
    contexts: ContextsSchema = field(default_factory=ContextsSchema)


@dataclass
class FillSchema:
    """Outcome-store fill before training: every (context, speed) a later stage will need."""

    workers: int = 2
    """Processes simulating at once (one DEM thread each)."""
    train_grid: bool = True
    """Fill every speed of the env grid for each discrete training context."""
    eval_sweeps: bool = True
    """Fill the baseline sweep grids of the evaluation scenarios."""
    sampled_contexts: int = 0
    """Dirichlet training contexts: this many contexts drawn (seeded) from the training
    distribution are filled over the whole grid; their records make the segmentation dataset
    (0: the evaluation scenarios' sweeps do)."""


@dataclass
class EvaluationSchema:
    """Greedy evaluation (article Section 3.2.2) and the baselines beside it."""

    table4: bool = True
    """Play the article's Table 4 scenarios of the trained materials."""
    training_contexts: bool = False
    """Also play one scenario per discrete training context, from the highest speed."""
    random_scenarios: int = 20
    """Seeded random scenarios with PSDs held out from training (issue: 20)."""
    random_seed: int = 0
    """Seed of the random scenarios."""
    sweep_step: float = 0.05
    """Speed step [m/s] of the brute-force sweep on training contexts."""
    random_sweep_step: float = 0.05
    """Speed step [m/s] of the brute-force sweep on random scenarios (coarser at laptop)."""
    snapshots: int = 4
    """Frames shown per Table 4 trace (Figs. 24/26)."""
    agreement_records: int = 12
    """Records scored with segmenter and ground-truth masks (reward agreement)."""


@dataclass
class SweepSchema:
    """Appendix A: one material and PSD over a list of speeds (Figs. A1/A2)."""

    material: str = "wood"
    """Material name (a key of ``materials``); the PSD is the ``psd`` group's."""
    speeds: List[float] = field(default_factory=lambda: [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0])
    """Belt speeds [m/s]."""


@dataclass
class PathsSchema:
    cache_dir: str = ".cache/afrlift"
    """Content-addressed caches (relative paths are taken from the directory you started in)."""
    store_dir: str = "${paths.cache_dir}/outcomes"
    """The outcome store (run records)."""


@dataclass
class Config:
    """The whole run. Groups: scene, material (as materials.wood / materials.paper), psd,
    vision, reward, rl, scale, experiment."""

    experiment_name: str = "default"
    stages: List[str] = field(default_factory=lambda: ["fill", "dataset", "segmenter", "a3c",
                                                       "evaluate", "report"])
    seed: int = 0
    """Seed of the measurements (part of every record's key)."""
    progress: bool = True
    """tqdm progress bars."""
    metric: str = "success_rate"
    """What run() returns for multirun: 'success_rate', 'within_one_step' or 'mean_outlet_share'."""
    scene: SceneSchema = field(default_factory=SceneSchema)
    materials: Dict[str, MaterialSchema] = field(default_factory=dict)
    psd: PSDSchema = field(default_factory=PSDSchema)
    infeed: InfeedSchema = field(default_factory=InfeedSchema)
    dem: DemRunSchema = field(default_factory=DemRunSchema)
    vision: VisionSchema = field(default_factory=VisionSchema)
    reward: RewardSchema = field(default_factory=RewardSchema)
    rl: RLSchema = field(default_factory=RLSchema)
    fill: FillSchema = field(default_factory=FillSchema)
    evaluation: EvaluationSchema = field(default_factory=EvaluationSchema)
    sweep: SweepSchema = field(default_factory=SweepSchema)
    paths: PathsSchema = field(default_factory=PathsSchema)
    monitor: MonitorSchema = field(default_factory=MonitorSchema)
    """A camera's video through the segmenter and Eq. (1) (stage "monitor", +experiment=monitor)."""


def register() -> None:
    """Store the schema as ``config_schema`` (config.yaml lists it first in its defaults)."""
    cs = ConfigStore.instance()
    cs.store(name="config_schema", node=Config)


register()
