"""The whole run as typed configs (:class:`Plan`) and the states its stages need.

A Plan is built once from the library's configs; its ``__post_init__`` checks what relates two
sections (the image's aspect and the scene's window, the evaluation steps and the env's grid,
the contexts' materials) and derives the training contexts and the evaluation scenarios. The
functions below answer the stages' shared questions: which (context, speed) states feed the
dataset, which speeds a baseline sweeps, how frames are rendered and which masks the reward sees.
"""
from __future__ import annotations

import dataclasses
import pathlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from afrlift.control import DirichletContexts, DiscreteContexts, ElevatorContext, EnvConfig
from afrlift.control.a3c_config import A3CConfig
from afrlift.control.evaluate import Scenario, random_scenarios, table4_scenarios
from afrlift.elevator import PSD, DemNumerics, Infeed, MaterialConfig, SceneConfig, StoreMeasure
from afrlift.pipeline.configs import (ContextsConfig, EvaluationConfig, FillConfig,
                                      MonitorStageConfig, SweepConfig, VisionConfig)
from afrlift.reward import RewardConfig
from afrlift.validation import PATH_NAME_RULE, is_int, is_path_name, require
from afrlift.vision import TrainConfig
from afrlift.vision.record_frames import RecordMasks, RenderSpec

METRICS = ("success_rate", "within_one_step", "mean_outlet_share", "best_outlet_share")
"""What a run can return for a multirun sweep."""


@dataclass(frozen=True)
class Plan:
    """Everything the stages need, as library objects."""

    experiment: str
    stages: tuple[str, ...]
    seed: int
    progress: bool
    metric: str
    scene: SceneConfig
    materials: dict[str, MaterialConfig]
    psd: PSD
    infeed: Infeed
    dem: DemNumerics
    reward: RewardConfig
    vision: VisionConfig
    a3c: A3CConfig
    env: EnvConfig
    rl_contexts: ContextsConfig
    fill: FillConfig
    evaluation: EvaluationConfig
    sweep: SweepConfig
    cache_dir: pathlib.Path
    store_dir: pathlib.Path
    monitor: MonitorStageConfig | None = None
    """The camera run of the ``monitor`` stage (None: no camera input; the stage is skipped)."""
    contexts: Any = field(init=False, repr=False)
    """The training-context sampler (DiscreteContexts or DirichletContexts)."""
    training_contexts: tuple[ElevatorContext, ...] = field(init=False, repr=False)
    """The discrete training contexts (empty for Dirichlet)."""
    scenarios: tuple[Scenario, ...] = field(init=False, repr=False)
    """The evaluation scenarios."""

    def __post_init__(self) -> None:
        from afrlift.pipeline.stages import NAMES
        for s in self.stages:
            require(s in NAMES, "", "stages", s, f"any of {list(NAMES)}")
        require(self.metric in METRICS, "", "metric", self.metric, ", ".join(f"'{m}'" for m in METRICS))
        require(is_int(self.seed, 0, 2**31 - 1), "", "seed", self.seed, "integer in [0, 2**31 - 1]")
        require(is_path_name(self.experiment), "", "experiment_name", self.experiment,
                PATH_NAME_RULE)
        require(len(self.materials) > 0, "", "materials", self.materials, "at least one material")
        for name, m in self.materials.items():
            require(m.name == name, "", f"materials.{name}.name", m.name, f"'{name}' (the key it is under)")
        r, e = self.reward, self.env
        require(abs(r.speed_min - e.speed_min) < 1e-9 and abs(r.speed_max - e.speed_max) < 1e-9, "",
                "reward.speed_min/speed_max", (r.speed_min, r.speed_max),
                f"equal to rl.env.speed_min/speed_max {(e.speed_min, e.speed_max)}")
        self._check_aspect()
        self._derive_contexts()
        # snapshots are scored greedily on the discrete training contexts' speed x infeed grids
        require(not self.a3c.snapshot_every or (e.two_action and self.training_contexts), "",
                "rl.a3c.snapshot_every", self.a3c.snapshot_every,
                "0 unless the env controls the infeed too (rl.env.infeed_actions) and the "
                "training contexts are discrete (rl.contexts.kind=discrete)")
        require(self.a3c.trainings == 1 or self.a3c.snapshot_every > 0, "", "rl.a3c.trainings",
                self.a3c.trainings, "1 unless rl.a3c.snapshot_every > 0 (the trainings are "
                "compared by their snapshots' scores)")
        for k in ("sweep_step", "random_sweep_step"):
            v = getattr(self.evaluation, k)
            require(e.speed_grid - 1e-9 <= v <= e.speed_max - e.speed_min
                    and abs(v / e.speed_grid - round(v / e.speed_grid)) < 1e-6, "", f"evaluation.{k}", v,
                    f"a multiple of rl.env.speed_grid = {e.speed_grid} in [{e.speed_grid}, "
                    f"{e.speed_max - e.speed_min}]")
        object.__setattr__(self, "scenarios", tuple(self._scenarios()))
        if "evaluate" in self.stages:
            ev = self.evaluation
            require(len(self.scenarios) > 0, "", "evaluation",
                    {"table4": ev.table4, "random_scenarios": ev.random_scenarios},
                    "at least one scenario (Table 4 of a trained material, training_contexts or "
                    "random_scenarios >= 1)")
        if "sweep" in self.stages:
            require(self.sweep.material in self.materials, "", "sweep.material", self.sweep.material,
                    f"one of {sorted(self.materials)}")

    def _check_aspect(self) -> None:
        """An orthographic camera has square pixels: the image must have the window's aspect."""
        d, w = self.vision.data, self.scene.window
        wx, wz = w[1] - w[0], w[3] - w[2]
        aspect = (d.width / wx) / (d.height / wz)
        require(abs(aspect - 1.0) <= 0.05, "", "vision.data.width/height", (d.width, d.height),
                f"an image with the aspect of scene.window ({wx:.3f} x {wz:.3f} m) within 5 %, i.e. "
                f"square pixels; this one has {d.width / wx:.0f} x {d.height / wz:.0f} px/m")

    def _derive_contexts(self) -> None:
        cx = self.rl_contexts
        for m in cx.materials:
            require(m in self.materials, "", "rl.contexts.materials", m,
                    f"names in materials {sorted(self.materials)}")
            require(m in self.env.materials, "", "rl.contexts.materials", m,
                    f"names in rl.env.materials {self.env.materials}")
        require(len(self.psd.radii) == 3, "", "psd.radii", self.psd.radii,
                "three radii (the observation has 3 PSD entries)")
        training: tuple[ElevatorContext, ...] = ()
        try:
            if cx.kind == "discrete":
                psds = list(cx.psds) or [tuple(self.psd.mass_fractions())]
                training = tuple(ElevatorContext(m, p, cx.infeed_rate) for m in cx.materials for p in psds)
                sampler = DiscreteContexts(training)
            else:
                excl = tuple(s.context.psd for s in table4_scenarios()) if cx.hold_out_table4 else ()
                sampler = DirichletContexts(materials=cx.materials, alpha=cx.alpha,
                                            resolution=cx.resolution, infeed_rate=cx.infeed_rate,
                                            exclude=excl, min_distance=cx.min_distance)
        except ValueError as exc:
            raise ValueError(f"rl.contexts: {exc}") from exc
        object.__setattr__(self, "contexts", sampler)
        object.__setattr__(self, "training_contexts", training)

    def _scenarios(self) -> list[Scenario]:
        ev, cx, env = self.evaluation, self.rl_contexts, self.env
        scen: list[Scenario] = []
        if ev.table4:
            scen += [s for s in table4_scenarios(cx.infeed_rate) if s.context.material in cx.materials]
        if ev.training_contexts:
            scen += [Scenario(f"train_{k:02d}", ctx, float(env.speed_max))
                     for k, ctx in enumerate(self.training_contexts)]
        if ev.random_scenarios:
            try:
                scen += random_scenarios(ev.random_scenarios, seed=ev.random_seed,
                                         exclude_psds=[c.psd for c in self.training_contexts],
                                         materials=cx.materials, speeds=env.grid(),
                                         min_distance=cx.min_distance, infeed_rate=cx.infeed_rate)
            except ValueError as exc:
                raise ValueError(f"evaluation: {exc}") from exc
        return scen

    @property
    def train(self) -> TrainConfig:
        return self.vision.train


# ---- the states the stages need -------------------------------------------------------------
def measure(plan: Plan) -> StoreMeasure:
    """The plan's ``(context, speed) -> RunRecord`` through its outcome store."""
    return StoreMeasure(store_root=str(plan.store_dir), scene=plan.scene,
                        materials=tuple(sorted(plan.materials.items())), radii=tuple(plan.psd.radii),
                        dem=plan.dem, seed=plan.seed)


def request(plan: Plan, material: str, speed: float):
    """The MeasurementRequest of ``material`` at ``speed`` with the plan's PSD and infeed."""
    ctx = ElevatorContext(material, tuple(plan.psd.mass_fractions()),
                          plan.infeed.value if plan.infeed.unit == "m/s" else 0.5)
    return measure(plan).request(ctx, speed)


def sweep_grid(plan: Plan, step: float) -> np.ndarray:
    env = plan.env
    n = int(round((env.speed_max - env.speed_min) / step))
    return np.round(env.speed_min + step * np.arange(n + 1), 6)


def baseline_grid(plan: Plan, context: ElevatorContext) -> np.ndarray:
    """The brute-force sweep's speeds for ``context`` (finer on the training contexts)."""
    ev = plan.evaluation
    return sweep_grid(plan, ev.sweep_step if context in plan.training_contexts else ev.random_sweep_step)


def sweep_context(plan: Plan) -> ElevatorContext:
    """Appendix A's context: the sweep's material with the ``psd`` group's fractions."""
    return ElevatorContext(plan.sweep.material, tuple(plan.psd.mass_fractions()),
                           plan.infeed.value if plan.infeed.unit == "m/s" else 0.5)


def at_infeed_rates(plan: Plan, states) -> list[tuple[ElevatorContext, float]]:
    """``states`` as they are in the single-action mode; in the two-action mode
    (``rl.env.infeed_actions`` set) each (context, speed) at every rate of the env's infeed grid."""
    states = list(states)
    if not plan.env.two_action:
        return states
    rates = [float(r) for r in plan.env.infeed_grid()]
    return [(dataclasses.replace(c, infeed_rate=r), v) for c, v in states for r in rates]


def sweep_states(plan: Plan, context: ElevatorContext) -> list[tuple[ElevatorContext, float]]:
    """The brute-force sweep's states of one scenario: its speeds (x the infeed grid in the
    two-action mode)."""
    return at_infeed_rates(plan, [(context, float(v)) for v in baseline_grid(plan, context)])


def train_states(plan: Plan) -> list[tuple[ElevatorContext, float]]:
    """The (context, speed) states whose records feed the dataset: every grid speed (x every
    infeed rate in the two-action mode) of the discrete training contexts, else of
    ``fill.sampled_contexts`` drawn contexts, else the evaluation scenarios' sweep grids."""
    if plan.training_contexts:
        return at_infeed_rates(plan, [(c, float(v)) for c in plan.training_contexts
                                      for v in plan.env.grid()])
    k = plan.fill.sampled_contexts
    if k:
        rng = np.random.default_rng([plan.seed, 11])
        ctxs = list(dict.fromkeys(plan.contexts.sample(rng) for _ in range(k)))
        return at_infeed_rates(plan, [(c, float(v)) for c in ctxs for v in plan.env.grid()])
    return [st for s in plan.scenarios for st in sweep_states(plan, s.context)]


def render_spec(plan: Plan, style: str = "training", shifted_bank: bool = False,
                seed_offset: int = 0) -> RenderSpec:
    d = plan.vision.data
    return RenderSpec(width=d.width, height=d.height,
                      sprites_per_material=d.shifted_sprites if shifted_bank else d.sprites_per_material,
                      sprite_seed=d.seed + (1000 if shifted_bank else 0),
                      sprite_cache=str(plan.cache_dir / "vision" / "sprites"),
                      photos=() if shifted_bank else d.photos, style=style, seed=d.seed + seed_offset)


def truth_masks(plan: Plan) -> RecordMasks:
    return RecordMasks("truth", render_spec(plan), str(plan.cache_dir / "masks"))


def reward_masks(plan: Plan, segmenter=None) -> RecordMasks:
    """The masks the reward sees (``vision.mask_source``); ``segmenter``: a SegmenterResult."""
    if plan.vision.mask_source == "truth":
        return truth_masks(plan)
    if segmenter is None:
        raise ValueError("vision.mask_source = 'segmenter' needs the segmenter stage's result")
    return RecordMasks("segmenter", render_spec(plan), str(plan.cache_dir / "masks"),
                       checkpoint=str(segmenter.checkpoint), checkpoint_sha256=segmenter.checkpoint_sha256)
