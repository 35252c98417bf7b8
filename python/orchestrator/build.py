"""The config, once, into the library's typed configs: :func:`build_plan` returns a
:class:`~afrlift.pipeline.Plan`.

Every library config validates itself when built; a rejection here becomes a
:class:`ConfigError` that names the config key (``scene.slice_width``), the value and the
allowed range, before any stage has started.
"""
from __future__ import annotations

import dataclasses
import logging
import pathlib

from afrlift.control import ElevatorContext, EnvConfig
from afrlift.control.a3c import A3CConfig
from afrlift.elevator import PSD, DemNumerics, Infeed, MaterialConfig, SceneConfig
from afrlift.pipeline import Plan
from afrlift.pipeline.configs import (ContextsConfig, DatasetConfig, EvaluationConfig, FillConfig,
                                      ModelSize, SweepConfig, VisionConfig, from_mapping)
from afrlift.pipeline.plan import measure
from afrlift.reward import RewardConfig
from afrlift.validation import InvalidValue
from afrlift.vision import TrainConfig

log = logging.getLogger("orchestrator")


class ConfigError(ValueError):
    """A configuration value that the library rejects."""


def _make(key: str, factory, *args, **kwargs):
    """Call ``factory``; its rejection becomes a ConfigError named from the config key."""
    try:
        obj = factory(*args, **kwargs)
    except InvalidValue as exc:
        raise ConfigError(f"config {exc.under(key) if key else exc}") from exc
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"config '{key}': {exc}" if key else f"config {exc}") from exc
    log.debug("built %s = %r", key, obj)
    return obj


def _vision(v: dict, progress: bool) -> VisionConfig:
    size = _make("vision", from_mapping, ModelSize, {k: v.get(k) for k in (
        "model_width", "unet_widths", "crop_size")} | {"unet_patch_size": v.get("unet_patch_size", 1),
                                                       "unet_light_channels": v.get("unet_light_channels") or ()})
    tr = size.apply(v["train"])
    tr["progress"] = bool(tr["progress"] and progress)
    train = _make("vision.train", TrainConfig.from_dict, tr)
    data = _make("vision.data", from_mapping, DatasetConfig, v["data"])
    return _make("vision", VisionConfig, data=data, train=train, mask_source=v["mask_source"],
                 samples=v["samples"])


def _photos_exist(data: DatasetConfig, base: pathlib.Path) -> None:
    for m, folder in data.photos:
        if not ((base / folder).is_dir() or pathlib.Path(folder).is_dir()):
            raise ConfigError(f"config 'vision.data.photos.{m}' = {folder!r} is not allowed; "
                              f"allowed: an existing folder of photos")


def _without_missing_baseline(plan: Plan) -> Plan:
    """The DQN baseline (``evaluation.dqn_steps`` > 0) needs the optional Stable-Baselines3. Where
    it is not installed the run goes on without the baseline, said at start-up with the command
    that adds it: the main job works from a plain install, and the user learns before the fill
    that the comparison will be missing."""
    import importlib.util
    if plan.evaluation.dqn_steps > 0 and importlib.util.find_spec("stable_baselines3") is None:
        log.warning("config 'evaluation.dqn_steps' = %d asks for the DQN baseline, which needs "
                    "Stable-Baselines3 (not installed): running without it; pip install "
                    "'afrlift[sb3]' adds it (evaluation.dqn_steps=0 silences this)",
                    plan.evaluation.dqn_steps)
        return dataclasses.replace(plan, evaluation=dataclasses.replace(plan.evaluation, dqn_steps=0))
    return plan


def build_plan(c: dict, base_dir: str | pathlib.Path = ".", run_dir: str | pathlib.Path | None = None) -> Plan:
    """``c``: the resolved config as plain containers (``OmegaConf.to_container``); relative
    paths start at ``base_dir``; ``run_dir``: where the run writes (default ``base_dir``)."""
    from orchestrator.monitor import monitor_stage_config
    base = pathlib.Path(base_dir)
    run = pathlib.Path(run_dir).resolve() if run_dir is not None else base.resolve()
    materials = {name: _make(f"materials.{name}", MaterialConfig.from_dict, d)
                 for name, d in c["materials"].items()}
    reward = _make("reward", lambda d: RewardConfig(**d), c["reward"])
    env_d = dict(c["rl"]["env"], actions=tuple(c["rl"]["env"]["actions"]),
                 materials=tuple(c["rl"]["env"]["materials"]))
    vision = _vision(c["vision"], bool(c["progress"]))
    _photos_exist(vision.data, base)

    def path(p: str) -> pathlib.Path:
        q = pathlib.Path(p)
        return (q if q.is_absolute() else base / q).resolve()

    scene = _make("scene", SceneConfig.from_dict, c["scene"])
    monitor = _make("monitor", monitor_stage_config, c["monitor"], scene, reward, tuple(c["stages"]),
                    base.resolve(), run)
    plan = _make("", Plan, experiment=c["experiment_name"], stages=tuple(c["stages"]), seed=int(c["seed"]),
                 progress=bool(c["progress"]), metric=c["metric"], scene=scene, materials=materials,
                 psd=_make("psd", PSD.from_dict, c["psd"]),
                 infeed=_make("infeed", Infeed.from_dict, c["infeed"]),
                 dem=_make("dem", DemNumerics.from_dict, c["dem"]), reward=reward, vision=vision,
                 a3c=_make("rl.a3c", lambda d: A3CConfig(**d), c["rl"]["a3c"]),
                 env=_make("rl.env", lambda d: EnvConfig(reward=reward, **d), env_d),
                 rl_contexts=_make("rl.contexts", from_mapping, ContextsConfig, c["rl"]["contexts"]),
                 fill=_make("fill", from_mapping, FillConfig, c["fill"]),
                 evaluation=_make("evaluation", from_mapping, EvaluationConfig, c["evaluation"]),
                 sweep=_make("sweep", from_mapping, SweepConfig, c["sweep"]),
                 cache_dir=path(c["paths"]["cache_dir"]), store_dir=path(c["paths"]["store_dir"]),
                 monitor=monitor)
    plan = _without_missing_baseline(plan)
    # every request the stages will make can be built (slice width vs radii, speeds)
    m, cx = measure(plan), plan.rl_contexts
    for name in cx.materials:
        _make("scene/psd", m.request, ElevatorContext(name, tuple(plan.psd.mass_fractions()),
                                                      cx.infeed_rate), plan.env.speed_min)
    for name in ("scene", "dem", "reward", "train", "a3c", "env", "contexts"):
        log.info("config %-8s -> %r", name, getattr(plan, name))
    return plan
