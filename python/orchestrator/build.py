"""The config, once, into the library's dataclasses: :func:`build_plan` returns a :class:`Plan`.

Every library dataclass validates itself when built; a failure here becomes a
:class:`ConfigError` that names the config key (``scene.slice_width``), the value and the
allowed range, before any stage has started.
"""
from __future__ import annotations

import dataclasses
import logging
import pathlib
from dataclasses import dataclass
from typing import Any

from afrlift.control import DirichletContexts, DiscreteContexts, ElevatorContext, EnvConfig
from afrlift.control.a3c import A3CConfig
from afrlift.control.evaluate import Scenario, random_scenarios, table4_scenarios
from afrlift.elevator import PSD, Infeed, MaterialConfig, RunConfig, SceneConfig
from afrlift.reward import RewardConfig
from afrlift.vision import TrainConfig
from afrlift.vision.models import UNet

from orchestrator.schema import STAGES

log = logging.getLogger("orchestrator")


class ConfigError(ValueError):
    """A configuration value that the library (or the orchestrator) rejects."""


def _make(key: str, factory, *args, **kwargs):
    """Call ``factory`` and re-raise its ValueError/TypeError as ConfigError under ``key``."""
    try:
        obj = factory(*args, **kwargs)
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"config '{key}': {exc}") from exc
    log.debug("built %s = %r", key, obj)
    return obj


def _check(cond: bool, key: str, value: Any, allowed: str) -> None:
    if not cond:
        raise ConfigError(f"config '{key}' = {value!r} is not allowed; allowed: {allowed}")


@dataclass(frozen=True)
class Plan:
    """Everything the stages need, as library objects (plus the orchestrator's own sections
    as plain dicts)."""

    experiment: str
    stages: tuple[str, ...]
    seed: int
    progress: bool
    metric: str
    scene: SceneConfig
    materials: dict
    psd: PSD
    infeed: Infeed
    dem: RunConfig
    reward: RewardConfig
    train: TrainConfig
    a3c: A3CConfig
    env: EnvConfig
    contexts: Any
    training_contexts: tuple[ElevatorContext, ...]
    """The discrete training contexts (empty for Dirichlet)."""
    scenarios: tuple[Scenario, ...]
    vision: dict
    fill: dict
    evaluation: dict
    sweep: dict
    cache_dir: pathlib.Path
    store_dir: pathlib.Path

    def training_psds(self) -> list[tuple[float, ...]]:
        return [c.psd for c in self.training_contexts]


def model_kwargs_for(model: str, width: int, unet_widths: list[int] | None = None,
                     unet_patch_size: int = 1) -> dict:
    """Keyword arguments of the vision model at ``vision.model_width`` (a UNET takes
    ``vision.unet_widths`` instead when that is set, and ``vision.unet_patch_size``)."""
    if model == "unet":
        kw = {"widths": list(unet_widths)} if unet_widths else {"width": width}
        return {**kw, "patch_size": unet_patch_size} if unet_patch_size > 1 else kw
    if model == "transunet":
        if width >= 64:
            return {}
        return {"widths": [width, 2 * width, 4 * width], "embed_dim": 8 * width, "num_heads": 4,
                "mlp_dim": 16 * width, "decoder_width": 8 * width, "dropout": 0.0}
    return {}


def build_plan(c: dict, base_dir: str | pathlib.Path = ".") -> Plan:
    """``c``: the resolved config as plain containers (``OmegaConf.to_container``)."""
    base = pathlib.Path(base_dir)
    stages = tuple(c["stages"])
    for s in stages:
        _check(s in STAGES, "stages", s, f"any of {list(STAGES)}")
    _check(c["metric"] in ("success_rate", "within_one_step", "mean_outlet_share", "best_outlet_share"),
           "metric", c["metric"], "'success_rate', 'within_one_step', 'mean_outlet_share', "
           "'best_outlet_share'")
    scene = _make("scene", SceneConfig.from_dict, c["scene"])
    _check(len(c["materials"]) > 0, "materials", c["materials"], "at least one material")
    materials = {name: _make(f"materials.{name}", MaterialConfig.from_dict, d)
                 for name, d in c["materials"].items()}
    for name, m in materials.items():
        _check(m.name == name, f"materials.{name}.name", m.name, f"'{name}' (the key it is under)")
    psd = _make("psd", PSD.from_dict, c["psd"])
    infeed = _make("infeed", Infeed.from_dict, c["infeed"])
    dem = _make("dem", RunConfig.from_dict, c["dem"])
    reward = _make("reward", lambda d: RewardConfig(**d), c["reward"])
    tr = dict(c["vision"]["train"])
    tr["progress"] = bool(tr["progress"] and c["progress"])
    w, uw = c["vision"].get("model_width"), c["vision"].get("unet_widths")
    ps = c["vision"].get("unet_patch_size", 1)
    if uw is not None:
        _check(isinstance(uw, list) and 1 <= len(uw) <= 8 and all(isinstance(k, int) and 1 <= k <= 1024
                                                                   for k in uw),
               "vision.unet_widths", uw, "a list of 1 to 8 channel counts in [1, 1024]")
    _check(isinstance(ps, int) and 1 <= ps <= 8, "vision.unet_patch_size", ps, "integer in [1, 8]")
    if w is not None:
        _check(isinstance(w, int) and 1 <= w <= 1024, "vision.model_width", w, "integer in [1, 1024]")
        tr["model_kwargs"] = model_kwargs_for(tr["model"], w, uw, ps)
    elif tr["model"] == "unet" and uw is not None:
        tr["model_kwargs"] = model_kwargs_for("unet", 0, uw, ps)
    elif tr["model"] == "unet" and ps > 1:
        tr["model_kwargs"] = {**(tr.get("model_kwargs") or {}), "patch_size": ps}
    crop = c["vision"].get("crop_size")
    if crop is not None and tr["model"] == "unet":
        tr["crop_size"] = list(crop)
    train = _make("vision.train", TrainConfig.from_dict, tr)
    a3c = _make("rl.a3c", lambda d: A3CConfig(**d), c["rl"]["a3c"])
    env_d = dict(c["rl"]["env"])
    env_d["actions"] = tuple(env_d["actions"])
    env_d["materials"] = tuple(env_d["materials"])
    env = _make("rl.env", lambda d: EnvConfig(reward=reward, **d), env_d)
    _check(abs(reward.speed_min - env.speed_min) < 1e-9 and abs(reward.speed_max - env.speed_max) < 1e-9,
           "reward.speed_min/speed_max", (reward.speed_min, reward.speed_max),
           f"equal to rl.env.speed_min/speed_max {(env.speed_min, env.speed_max)}")

    vis = c["vision"]
    _check(vis["mask_source"] in ("segmenter", "truth"), "vision.mask_source", vis["mask_source"],
           "'segmenter' or 'truth'")
    d = vis["data"]
    for k in ("width", "height"):
        _check(isinstance(d[k], int) and 8 <= d[k] <= 8192, f"vision.data.{k}", d[k], "integer in [8, 8192]")
        _check(d[k] % 16 == 0, f"vision.data.{k}", d[k],
               "a multiple of 16 (the networks halve the image four times; article: 496 x 320)")
    if train.model == "unet":        # a patch stem or a deeper net needs more than 16
        stride = UNet.stride_for(**train.model_kwargs)
        for k in ("width", "height"):
            _check(d[k] % stride == 0, f"vision.data.{k}", d[k],
                   f"a multiple of the UNET's stride {stride} (patch size x 2**depth)")
        if train.crop_size is not None:
            _check(all(k % stride == 0 for k in train.crop_size), "vision.crop_size", list(train.crop_size),
                   f"multiples of the UNET's stride {stride} (patch size x 2**depth)")
    # An orthographic camera has square pixels: the image must have the window's aspect.
    wx, wz = scene.window[1] - scene.window[0], scene.window[3] - scene.window[2]
    aspect = (d["width"] / wx) / (d["height"] / wz)
    _check(abs(aspect - 1.0) <= 0.05, "vision.data.width/height", (d["width"], d["height"]),
           f"an image with the aspect of scene.window ({wx:.3f} x {wz:.3f} m) within 5 %, i.e. "
           f"square pixels; this one has {d['width'] / wx:.0f} x {d['height'] / wz:.0f} px/m")
    for k in ("train_images", "test_images", "shifted_images"):
        _check(isinstance(d[k], int) and 1 <= d[k] <= 10**6, f"vision.data.{k}", d[k], "integer in [1, 1e6]")
    _check(0.0 < d["test_record_fraction"] < 1.0, "vision.data.test_record_fraction",
           d["test_record_fraction"], "(0, 1)")
    for k in ("sprites_per_material", "shifted_sprites"):
        _check(isinstance(d[k], int) and 1 <= d[k] <= 100_000, f"vision.data.{k}", d[k], "integer in [1, 100000]")
    for m, folder in d["photos"].items():
        _check((base / folder).is_dir() or pathlib.Path(folder).is_dir(), f"vision.data.photos.{m}",
               folder, "an existing folder of photos")

    # contexts
    cx = c["rl"]["contexts"]
    _check(cx["kind"] in ("discrete", "dirichlet"), "rl.contexts.kind", cx["kind"],
           "'discrete' or 'dirichlet'")
    for m in cx["materials"]:
        _check(m in materials, "rl.contexts.materials", m, f"names in materials {sorted(materials)}")
        _check(m in env.materials, "rl.contexts.materials", m, f"names in rl.env.materials {env.materials}")
    _check(len(cx["materials"]) > 0, "rl.contexts.materials", cx["materials"], "at least one name")
    _check(len(psd.radii) == 3, "psd.radii", psd.radii, "three radii (the observation has 3 PSD entries)")
    training: tuple[ElevatorContext, ...] = ()
    if cx["kind"] == "discrete":
        psds = [tuple(p) for p in cx["psds"]] or [tuple(psd.mass_fractions())]
        training = tuple(_make("rl.contexts", ElevatorContext, m, p, cx["infeed_rate"])
                         for m in cx["materials"] for p in psds)
        contexts = _make("rl.contexts", DiscreteContexts, training)
    else:
        excl = tuple(s.context.psd for s in table4_scenarios()) if cx["hold_out_table4"] else ()
        contexts = _make("rl.contexts", DirichletContexts, materials=tuple(cx["materials"]),
                         alpha=tuple(cx["alpha"]), resolution=cx["resolution"],
                         infeed_rate=cx["infeed_rate"], exclude=excl,
                         min_distance=cx["min_distance"])

    ev = c["evaluation"]
    _check(isinstance(ev["random_scenarios"], int) and 0 <= ev["random_scenarios"] <= 1000,
           "evaluation.random_scenarios", ev["random_scenarios"], "integer in [0, 1000]")
    for k in ("sweep_step", "random_sweep_step"):
        _check(env.speed_grid - 1e-9 <= ev[k] <= env.speed_max - env.speed_min
               and abs(ev[k] / env.speed_grid - round(ev[k] / env.speed_grid)) < 1e-6,
               f"evaluation.{k}", ev[k], f"a multiple of rl.env.speed_grid = {env.speed_grid} "
               f"in [{env.speed_grid}, {env.speed_max - env.speed_min}]")
    scen: list[Scenario] = []
    if ev["table4"]:
        scen += [s for s in table4_scenarios(cx["infeed_rate"]) if s.context.material in cx["materials"]]
    if ev["training_contexts"]:
        scen += [Scenario(f"train_{k:02d}", ctx, float(env.speed_max)) for k, ctx in enumerate(training)]
    if ev["random_scenarios"]:
        excl = [ctx.psd for ctx in training]
        scen += _make("evaluation", random_scenarios, ev["random_scenarios"], seed=ev["random_seed"],
                      exclude_psds=excl, materials=tuple(cx["materials"]),
                      speeds=env.grid(), min_distance=cx["min_distance"], infeed_rate=cx["infeed_rate"])
    if "evaluate" in stages:
        _check(len(scen) > 0, "evaluation", {"table4": ev["table4"], "random_scenarios": ev["random_scenarios"]},
               "at least one scenario (Table 4 of a trained material, training_contexts or random_scenarios >= 1)")

    sw = c["sweep"]
    if "sweep" in stages:
        _check(sw["material"] in materials, "sweep.material", sw["material"], f"one of {sorted(materials)}")
        _check(len(sw["speeds"]) > 0, "sweep.speeds", sw["speeds"], "at least one speed")
        for v in sw["speeds"]:
            _check(0.1 <= v <= 5.0, "sweep.speeds", v, "speeds in [0.1, 5.0] m/s")
    _check(isinstance(c["fill"]["sampled_contexts"], int) and 0 <= c["fill"]["sampled_contexts"] <= 10**5,
           "fill.sampled_contexts", c["fill"]["sampled_contexts"], "integer in [0, 100000]")
    _check(isinstance(c["fill"]["workers"], int) and 1 <= c["fill"]["workers"] <= 1024,
           "fill.workers", c["fill"]["workers"], "integer in [1, 1024]")
    _check(c["fill"]["backend"] in ("local", "ray"), "fill.backend", c["fill"]["backend"], "'local' or 'ray'")
    _check(isinstance(c["fill"]["ray_max_retries"], int) and 0 <= c["fill"]["ray_max_retries"] <= 100,
           "fill.ray_max_retries", c["fill"]["ray_max_retries"], "integer in [0, 100]")
    if c["fill"]["backend"] == "ray" and "fill" in stages:
        from afrlift.elevator.ray_runner import ray_available
        _check(ray_available(), "fill.backend", "ray", "'local' (Ray is not installed: pip install 'afrlift[ray]')")

    def path(p: str) -> pathlib.Path:
        q = pathlib.Path(p)
        return (q if q.is_absolute() else base / q).resolve()

    plan = Plan(experiment=c["experiment_name"], stages=stages, seed=int(c["seed"]),
                progress=bool(c["progress"]), metric=c["metric"], scene=scene,
                materials=materials, psd=psd, infeed=infeed, dem=dem, reward=reward, train=train,
                a3c=a3c, env=env, contexts=contexts, training_contexts=training,
                scenarios=tuple(scen), vision=vis, fill=dict(c["fill"]), evaluation=dict(ev),
                sweep=dict(sw), cache_dir=path(c["paths"]["cache_dir"]),
                store_dir=path(c["paths"]["store_dir"]))
    # check every request the stages will make can be built (slice width vs radii, speeds)
    from orchestrator.adapters import StoreMeasure
    meas = StoreMeasure.from_plan(plan)
    for m in cx["materials"]:
        _make("scene/psd", meas.request, ElevatorContext(m, tuple(psd.mass_fractions()),
                                                        cx["infeed_rate"]), env.speed_min)
    for name in ("scene", "dem", "reward", "train", "a3c", "env", "contexts"):
        log.info("config %-8s -> %r", name, getattr(plan, name))
    return plan


def replace_plan(plan: Plan, **changes) -> Plan:
    return dataclasses.replace(plan, **changes)
