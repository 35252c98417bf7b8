"""Structured-config schemas of the Hydra app, registered in Hydra's ConfigStore.

The library's frozen dataclasses (``SceneConfig``, ``MaterialConfig``, ``PSD``, ``Infeed``,
``DemNumerics``, ``RewardConfig``, ``TrainConfig``, ``A3CConfig``, ``EnvConfig``,
``MonitorConfig``) are the truth:
their schemas here are *derived* from them (field names, types, defaults), so a field added to
the library appears in the config without a second copy to keep in sync. OmegaConf checks
names and types when the YAML is merged onto the schema (an unknown key or ``speed_grid=abc``
fails at composition); the library dataclasses check ranges when :mod:`orchestrator.build`
turns the config into them, and every error names the config key, the value and the range.

The pipeline's sections (vision data, contexts, fill, evaluation, sweep) are derived the same
way from ``afrlift.pipeline.configs``; only ``paths`` and the top level are written out here.
"""
from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import MISSING, dataclass, field
from typing import Any, Dict, List, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf

from afrlift.control.a3c_config import A3CConfig
from afrlift.control.env import EnvConfig
from afrlift.elevator import PSD, DemNumerics, Infeed, MaterialConfig, SceneConfig
from afrlift.monitor.config import MonitorConfig
from afrlift.validation import PATH_NAME_RULE, is_path_name
from afrlift.pipeline.configs import (ContextsConfig, DatasetConfig, EvaluationConfig, FillConfig,
                                      ModelSize, SweepConfig, VisionConfig)
from afrlift.reward import RewardConfig
from afrlift.vision import TrainConfig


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


def derive_schema(cls, name: str, exclude: tuple[str, ...] = (), overrides: dict | None = None,
                  add: type | None = None) -> type:
    """A mutable dataclass with the fields, OmegaConf types and defaults of library ``cls``
    (and of ``add`` after them); ``overrides``: {field: (type, dataclasses.field)} where the
    config spells a field otherwise than the library."""
    overrides = overrides or {}
    specs = []
    for c in (cls, add) if add is not None else (cls,):
        specs += _specs(c, exclude, overrides)
    schema = dataclasses.make_dataclass(name, specs)
    schema.__module__ = __name__
    schema.__doc__ = f"Schema of {cls.__module__}.{cls.__qualname__} (derived; see its docstrings)."
    globals()[name] = schema
    return schema


def _specs(cls, exclude, overrides) -> list:
    hints = typing.get_type_hints(cls)
    specs = []
    for f in dataclasses.fields(cls):
        if f.name in exclude:
            continue
        if f.name in overrides:
            specs.append((f.name, *overrides[f.name]))
            continue
        default = f.default if f.default is not MISSING else (
            f.default_factory() if f.default_factory is not MISSING else MISSING)
        default = _plain(default)
        if isinstance(default, (list, dict)):
            specs.append((f.name, _omega_type(hints[f.name]),
                          field(default_factory=lambda d=default: type(d)(d))))
        else:
            specs.append((f.name, _omega_type(hints[f.name]), field(default=default)))
    return specs


SceneSchema = derive_schema(SceneConfig, "SceneSchema")
MaterialSchema = derive_schema(MaterialConfig, "MaterialSchema")
PSDSchema = derive_schema(PSD, "PSDSchema")
InfeedSchema = derive_schema(Infeed, "InfeedSchema")
DemSchema = derive_schema(DemNumerics, "DemSchema")
RewardSchema = derive_schema(RewardConfig, "RewardSchema")
TrainSchema = derive_schema(TrainConfig, "TrainSchema")
A3CSchema = derive_schema(A3CConfig, "A3CSchema")
EnvSchema = derive_schema(EnvConfig, "EnvSchema", exclude=("reward",))
MonitorSchema = derive_schema(MonitorConfig, "MonitorSchema", exclude=("geometry", "reward"), overrides={
    # required in the library; empty here until +experiment=monitor or the command line sets them
    "input": (str, field(default="")), "checkpoint": (str, field(default="")),
    "window_corners": (List[Any], field(default_factory=list))})
"""The monitor section: the scene gives the window's geometry and the reward group Eq. (1)'s constants."""


DataSchema = derive_schema(DatasetConfig, "DataSchema", overrides={
    "photos": (Dict[str, str], field(default_factory=dict))})  # {material: folder} in YAML
FillSchema = derive_schema(FillConfig, "FillSchema")
EvaluationSchema = derive_schema(EvaluationConfig, "EvaluationSchema")
SweepSchema = derive_schema(SweepConfig, "SweepSchema")
ContextsSchema = derive_schema(ContextsConfig, "ContextsSchema")
VisionSchema = derive_schema(VisionConfig, "VisionSchema", overrides={
    "data": (DataSchema, field(default_factory=DataSchema)),
    "train": (TrainSchema, field(default_factory=TrainSchema))}, add=ModelSize)
"""The vision section: VisionConfig's fields and ModelSize's knobs side by side."""


@dataclass
class RLSchema:
    a3c: A3CSchema = field(default_factory=A3CSchema)
    env: EnvSchema = field(default_factory=EnvSchema)
    contexts: ContextsSchema = field(default_factory=ContextsSchema)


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
    stages: List[str] = field(default_factory=lambda: ["fill", "dataset", "segmenter", "monitor",
                                                       "a3c", "evaluate", "report"])
    """Stages to run, with what they need (``monitor`` runs only with a ``monitor.input``)."""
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
    dem: DemSchema = field(default_factory=DemSchema)
    vision: VisionSchema = field(default_factory=VisionSchema)
    reward: RewardSchema = field(default_factory=RewardSchema)
    rl: RLSchema = field(default_factory=RLSchema)
    fill: FillSchema = field(default_factory=FillSchema)
    evaluation: EvaluationSchema = field(default_factory=EvaluationSchema)
    sweep: SweepSchema = field(default_factory=SweepSchema)
    paths: PathsSchema = field(default_factory=PathsSchema)
    monitor: MonitorSchema = field(default_factory=MonitorSchema)
    """A camera's video through the segmenter and Eq. (1): stage "monitor" after the run's
    segmenter where monitor.input is given, or alone (+experiment=monitor)."""


def folder_name(value: str) -> str:
    """``${afrlift_folder:${experiment_name}}`` in hydra.run.dir / sweep.dir: the name, checked
    before Hydra makes the run's folder, so that a name like ``../../x`` writes nothing."""
    if not is_path_name(value):
        raise ValueError(f"experiment_name = {value!r} is not allowed; allowed: {PATH_NAME_RULE}")
    return value


def register() -> None:
    """Store the schema as ``config_schema`` (config.yaml lists it first in its defaults) and
    the resolver that checks names which become folders."""
    cs = ConfigStore.instance()
    cs.store(name="config_schema", node=Config)
    if not OmegaConf.has_resolver("afrlift_folder"):
        OmegaConf.register_new_resolver("afrlift_folder", folder_name)


register()
