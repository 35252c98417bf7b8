"""Gymnasium environment: set the belt speed of the bucket elevator (article Section 2.2.1-2.2.4).

Registered as ``afrlift/BucketElevator-v0``::

    env = gymnasium.make("afrlift/BucketElevator-v0", measure=store_measure, masks=segment,
                         contexts=DiscreteContexts((ElevatorContext("wood", (1/3, 1/3, 1/3)),)))

``measure(context, speed) -> RunRecord`` serves a state (the outcome store's ``get_or_run`` behind
it), ``masks(record) -> [mask (H, W) bool, ...]`` segments its frames (the trained segmenter, or
the compositor's ground truth). Both must be picklable for A3C's worker processes.

Action space: ``Discrete(5)``

    ===  =============================  ======================
    a    meaning                        default change [m/s]
    ===  =============================  ======================
    0    large decrease                 -0.25
    1    small decrease                 -0.10
    2    hold                            0.00
    3    small increase                 +0.10
    4    large increase                 +0.25
    ===  =============================  ======================

The new speed is clipped to [speed_min, speed_max] (0.5-2.0 m/s) and rounded to the
``speed_grid`` (0.05 m/s), so repeated states are served from the outcome store's cache.

Observation space: ``Box(0, 1, (6,), float32)``

    ===  ==================  ===========================================  =========
    i    quantity            normalisation                                 raw range
    ===  ==================  ===========================================  =========
    0    belt speed          (v - speed_min) / (speed_max - speed_min)    0.5-2.0 m/s
    1    material            index in ``materials`` / (len - 1)           wood=0, paper=1
    2    infeed rate         (rate - infeed_min) / (infeed_max - infeed_min) 0-1 m/s
    3    PSD r = 0.03 m      mass fraction                                0-1
    4    PSD r = 0.015 m     mass fraction                                0-1
    5    PSD r = 0.005 m     mass fraction                                0-1
    6    outlet share        m_o / m_i of the current state               0-1
    ===  ==================  ===========================================  =========

Entry 6 only with ``EnvConfig.observe_outcome`` (``Box(0, 1, (7,))``): what the camera
measures at the current setpoint (the start state is measured at reset), so the policy acts on
the outcome it sees as well as on the PSD it is told.

Rewards: Equation (1) of the state reached (:mod:`afrlift.reward.equation1`): +2 when
m_o >= 0.95 m_i; -2 + share when more than 30 % of the window's material is in the red region;
otherwise -1 + 0.9 share + 0.1 (1 - normalised speed).

Episode end: ``terminated`` when the reward is the success reward (+2); ``truncated`` after
``max_steps`` (25) steps otherwise.

Starting state: ``reset(seed)`` draws a context from ``contexts`` and a start speed from
``start_speeds`` (uniform over the speed grid when None), both with the env's ``np_random``.
``options={"context": ElevatorContext, "speed": float}`` pins either (evaluation scenarios).

``info`` (after a step): speed, m_i, m_o [kg per bucket], outlet_share, share (window share
outside the red region), red_fraction, branch, reward_terms (dict), record_key, step, context.

No rendering: frames of an evaluation are drawn by :mod:`afrlift.control.plots` from records.

Two-action mode (``EnvConfig.infeed_actions`` non-empty, e.g. ``(-0.25, 0.0, 0.25)``): the infeed
rate is controlled too. ``Discrete(len(actions) * len(infeed_actions))``; action ``a`` changes the
speed by ``actions[a // n]`` and the infeed rate by ``infeed_actions[a % n]`` (n =
``len(infeed_actions)``), the rate clipped to [infeed_rate_min, infeed_rate_max] (0.25-1.0 m/s)
and rounded to ``infeed_rate_grid``. The context of the episode carries the current rate, so a
(speed, infeed) state has its own record in the outcome store. ``reset`` draws the start rate
from ``start_infeed_rates`` (the infeed grid when None) unless ``options`` pins a context or
``infeed_rate``. With ``end_at_success`` False (the two-action experiments) an episode runs
``max_steps`` steps: the agent is paid every step, so it learns to move to the best feasible
state and hold there. ``info`` then carries ``infeed_rate`` and ``mass_flow`` [kg/s] too.
``change_cost`` is taken off the reward of a step that changes the speed or the rate, so that
holding the best state pays more than circling among feasible ones.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from afrlift.control.context import MATERIALS, ContextSampler, ElevatorContext
from afrlift.control.state_evaluator import MasksFn, MeasureFn, StateEvaluator, StepOutcome
from afrlift.reward.config import RewardConfig


@dataclass(frozen=True)
class EnvConfig:
    """Constants of the environment; validated when built."""

    actions: tuple[float, ...] = (-0.25, -0.1, 0.0, 0.1, 0.25)
    """Speed change per action [m/s]; must include 0 (hold)."""
    speed_min: float = 0.5
    """Lowest belt speed [m/s]."""
    speed_max: float = 2.0
    """Highest belt speed [m/s]."""
    speed_grid: float = 0.05
    """Speeds are rounded to multiples of this [m/s] (cache hits in the outcome store)."""
    max_steps: int = 25
    """Steps before truncation (article Table 2)."""
    materials: tuple[str, ...] = MATERIALS
    """Material names in observation order."""
    infeed_min: float = 0.0
    """Infeed rate [m/s] normalised to 0."""
    infeed_max: float = 1.0
    """Infeed rate [m/s] normalised to 1."""
    start_speeds: tuple[float, ...] | None = None
    """Start speeds drawn at reset [m/s]; None: uniform over the speed grid."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    """Equation (1) constants."""
    infeed_actions: tuple[float, ...] = ()
    """Infeed-rate change per action of the infeed axis [m/s], including 0; empty: the
    single-action mode (belt speed only, the article's)."""
    infeed_rate_min: float = 0.25
    """Lowest controllable infeed rate [m/s] (two-action mode)."""
    infeed_rate_max: float = 1.0
    """Highest controllable infeed rate [m/s] (two-action mode)."""
    infeed_rate_grid: float = 0.25
    """Infeed rates are rounded to infeed_rate_min + multiples of this [m/s]."""
    start_infeed_rates: tuple[float, ...] | None = None
    """Start infeed rates drawn at reset [m/s] (two-action mode); None: the infeed grid."""
    end_at_success: bool = True
    """End the episode at the first success (the article's); False: run max_steps steps."""
    change_cost: float = 0.0
    """Reward taken off a step that changes the belt speed or the infeed rate (0: the
    article's). With ``end_at_success`` False every feasible state pays each step, so without it
    a policy may circle among feasible states as well as hold one; a setpoint change costs the
    plant a transient, and this cost makes holding the best point the best return."""
    observe_outcome: bool = False
    """Append the outlet share m_o / m_i of the current state to the observation (entry 6; the
    start state is measured at reset): the feedback a controller has from the camera, so the
    policy can leave a setpoint it sees failing instead of mapping the PSD to a setpoint blind.
    False: the article's 6 entries."""

    def __post_init__(self) -> None:
        acts = tuple(float(a) for a in self.actions)
        if len(acts) < 2 or 0.0 not in acts or any(not math.isfinite(a) or abs(a) > 1.5 for a in acts):
            raise ValueError(f"EnvConfig.actions = {self.actions!r} must be >= 2 finite speed "
                             f"changes in [-1.5, 1.5] m/s including 0 (hold)")
        object.__setattr__(self, "actions", acts)
        if not (0.0 < self.speed_min < self.speed_max <= 10.0):
            raise ValueError(f"EnvConfig.speed_min = {self.speed_min!r}, speed_max = "
                             f"{self.speed_max!r} must satisfy 0 < speed_min < speed_max <= 10 m/s")
        if not (0.0 < self.speed_grid <= self.speed_max - self.speed_min):
            raise ValueError(f"EnvConfig.speed_grid = {self.speed_grid!r} is outside the allowed "
                             f"range (0, {self.speed_max - self.speed_min}] m/s")
        if not isinstance(self.max_steps, int) or not 1 <= self.max_steps <= 10_000:
            raise ValueError(f"EnvConfig.max_steps = {self.max_steps!r} must be an integer in "
                             f"[1, 10000]")
        if not self.materials or len(set(self.materials)) != len(self.materials):
            raise ValueError(f"EnvConfig.materials = {self.materials!r} must be distinct names")
        if not self.infeed_min < self.infeed_max:
            raise ValueError(f"EnvConfig.infeed_min = {self.infeed_min!r} must be below "
                             f"infeed_max = {self.infeed_max!r}")
        if self.start_speeds is not None:
            ss = tuple(float(s) for s in self.start_speeds)
            bad = [s for s in ss if not self.speed_min <= s <= self.speed_max]
            if not ss or bad:
                raise ValueError(f"EnvConfig.start_speeds = {self.start_speeds!r} must be a "
                                 f"non-empty list within [{self.speed_min}, {self.speed_max}] m/s")
            object.__setattr__(self, "start_speeds", ss)
        if not isinstance(self.reward, RewardConfig):
            raise ValueError(f"EnvConfig.reward must be a RewardConfig, got {self.reward!r}")
        self._check_infeed_axis()

    def _check_infeed_axis(self) -> None:
        ia = tuple(float(a) for a in self.infeed_actions)
        if ia and (0.0 not in ia or any(not math.isfinite(a) or abs(a) > 1.0 for a in ia)):
            raise ValueError(f"EnvConfig.infeed_actions = {self.infeed_actions!r} must be empty or "
                             f"finite infeed changes in [-1, 1] m/s including 0 (hold)")
        object.__setattr__(self, "infeed_actions", ia)
        if not (self.infeed_min <= self.infeed_rate_min < self.infeed_rate_max <= self.infeed_max):
            raise ValueError(f"EnvConfig.infeed_rate_min = {self.infeed_rate_min!r}, infeed_rate_max"
                             f" = {self.infeed_rate_max!r} must satisfy infeed_min ({self.infeed_min})"
                             f" <= infeed_rate_min < infeed_rate_max <= infeed_max ({self.infeed_max})")
        if self.infeed_rate_min <= 0.0:
            raise ValueError(f"EnvConfig.infeed_rate_min = {self.infeed_rate_min!r} m/s must be > 0")
        span = self.infeed_rate_max - self.infeed_rate_min
        if not (0.0 < self.infeed_rate_grid <= span):
            raise ValueError(f"EnvConfig.infeed_rate_grid = {self.infeed_rate_grid!r} is outside the "
                             f"allowed range (0, {span}] m/s")
        if self.start_infeed_rates is not None:
            rs = tuple(float(r) for r in self.start_infeed_rates)
            if not rs or any(not self.infeed_rate_min <= r <= self.infeed_rate_max for r in rs):
                raise ValueError(f"EnvConfig.start_infeed_rates = {self.start_infeed_rates!r} must "
                                 f"be a non-empty list within [{self.infeed_rate_min}, "
                                 f"{self.infeed_rate_max}] m/s")
            object.__setattr__(self, "start_infeed_rates", rs)
        if not isinstance(self.observe_outcome, bool):
            raise ValueError(f"EnvConfig.observe_outcome = {self.observe_outcome!r} must be true or "
                             f"false")
        if not isinstance(self.end_at_success, bool):
            raise ValueError(f"EnvConfig.end_at_success = {self.end_at_success!r} must be true or false")
        if not (isinstance(self.change_cost, (int, float)) and not isinstance(self.change_cost, bool)
                and math.isfinite(self.change_cost) and 0.0 <= self.change_cost <= 10.0):
            raise ValueError(f"EnvConfig.change_cost = {self.change_cost!r} must be a number in [0, 10]")

    @property
    def two_action(self) -> bool:
        """True when the infeed rate is controlled too."""
        return bool(self.infeed_actions)

    @property
    def n_obs(self) -> int:
        """Entries of the observation: 6, and the outlet share with ``observe_outcome``."""
        return 7 if self.observe_outcome else 6

    @property
    def n_actions(self) -> int:
        """Size of the discrete action space: speed changes x infeed changes."""
        return len(self.actions) * max(1, len(self.infeed_actions))

    def decode(self, action: int) -> tuple[float, float]:
        """(speed change, infeed change) [m/s] of a discrete action."""
        n = max(1, len(self.infeed_actions))
        d_inf = self.infeed_actions[action % n] if self.infeed_actions else 0.0
        return self.actions[action // n], d_inf

    def snap_infeed(self, rate: float) -> float:
        """Clip to [infeed_rate_min, infeed_rate_max] and round to the infeed grid [m/s]."""
        r = min(self.infeed_rate_max, max(self.infeed_rate_min, float(rate)))
        n = round((r - self.infeed_rate_min) / self.infeed_rate_grid)
        r = self.infeed_rate_min + n * self.infeed_rate_grid
        if r > self.infeed_rate_max + 1e-9:
            r -= self.infeed_rate_grid
        return round(r, 6)

    def infeed_grid(self) -> np.ndarray:
        """All controllable infeed rates [m/s], ascending."""
        n = int(math.floor((self.infeed_rate_max - self.infeed_rate_min) / self.infeed_rate_grid + 1e-9))
        return np.round(self.infeed_rate_min + self.infeed_rate_grid * np.arange(n + 1), 6)

    def snap(self, speed: float) -> float:
        """Clip to [speed_min, speed_max] and round to the grid [m/s]."""
        v = min(self.speed_max, max(self.speed_min, float(speed)))
        n = round((v - self.speed_min) / self.speed_grid)
        v = self.speed_min + n * self.speed_grid
        if v > self.speed_max + 1e-9:
            v -= self.speed_grid
        return round(v, 6)

    def grid(self) -> np.ndarray:
        """All speeds on the grid [m/s], ascending."""
        n = int(math.floor((self.speed_max - self.speed_min) / self.speed_grid + 1e-9))
        return np.round(self.speed_min + self.speed_grid * np.arange(n + 1), 6)


class BucketElevatorEnv(gym.Env):
    """Belt-speed control of the bucket elevator; see the module docstring for the tables."""

    metadata = {"render_modes": []}

    def __init__(self, measure: MeasureFn, masks: MasksFn, contexts: ContextSampler,
                 config: EnvConfig | None = None, render_mode: str | None = None) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode = {render_mode!r}: this environment does not render; "
                             f"allowed: None")
        self.config = config if config is not None else EnvConfig()
        if not hasattr(contexts, "sample"):
            raise ValueError(f"contexts must have sample(rng) -> ElevatorContext, got {contexts!r}")
        self.contexts = contexts
        self.evaluator = StateEvaluator(measure, masks, self.config.reward)
        self.render_mode = None
        self.action_space = spaces.Discrete(self.config.n_actions)
        self.observation_space = spaces.Box(0.0, 1.0, shape=(self.config.n_obs,), dtype=np.float32)
        self.context: ElevatorContext | None = None
        self.speed = float("nan")
        self.steps = 0
        self.last: StepOutcome | None = None
        self.observed_share = float("nan")

    # ---- observation and info in one place ------------------------------------------------
    def _get_obs(self) -> np.ndarray:
        c, ctx = self.config, self.context
        if ctx.material not in c.materials:
            raise ValueError(f"context material {ctx.material!r} is not one of EnvConfig.materials "
                             f"{c.materials}")
        mat = c.materials.index(ctx.material) / max(1, len(c.materials) - 1)
        obs = np.array([(self.speed - c.speed_min) / (c.speed_max - c.speed_min), mat,
                        (ctx.infeed_rate - c.infeed_min) / (c.infeed_max - c.infeed_min),
                        *ctx.psd], dtype=np.float32)
        if c.observe_outcome:
            obs = np.append(obs, np.float32(np.nan_to_num(self.observed_share, nan=0.0)))
        return np.clip(obs, 0.0, 1.0)

    def _get_info(self) -> dict:
        info = {"speed": self.speed, "step": self.steps, "context": self.context.to_dict()}
        if self.last is not None:
            t = self.last.terms
            info.update(m_i=self.last.m_i, m_o=self.last.m_o, outlet_share=self.last.outlet_share,
                        share=t.share, red_fraction=t.red_fraction, branch=t.branch,
                        reward_terms=t.to_dict(), record_key=self.last.record_key)
            if self.config.two_action:
                info.update(infeed_rate=self.context.infeed_rate, mass_flow=t.mass_flow)
        return info

    # ---- Gymnasium API ---------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        ctx = options.pop("context", None)
        speed = options.pop("speed", None)
        rate = options.pop("infeed_rate", None)
        if options:
            raise ValueError(f"reset options {sorted(options)} are unknown; allowed: "
                             f"'context', 'speed', 'infeed_rate'")
        self.context = ctx if ctx is not None else self.contexts.sample(self.np_random)
        if not isinstance(self.context, ElevatorContext):
            raise ValueError(f"context must be an ElevatorContext, got {self.context!r}")
        if self.config.two_action:
            if rate is None and ctx is None:
                pool = self.config.start_infeed_rates or self.config.infeed_grid()
                rate = pool[int(self.np_random.integers(len(pool)))]
            rate = self.config.snap_infeed(self.context.infeed_rate if rate is None else rate)
            self.context = dataclasses.replace(self.context, infeed_rate=rate)
        elif rate is not None:
            raise ValueError(f"reset option infeed_rate = {rate!r} needs the two-action mode "
                             f"(EnvConfig.infeed_actions non-empty)")
        if speed is None:
            pool = self.config.start_speeds if self.config.start_speeds else self.config.grid()
            speed = pool[int(self.np_random.integers(len(pool)))]
        self.speed = self.config.snap(speed)
        self.steps = 0
        self.last = None
        if self.config.observe_outcome:
            self.observed_share = self.evaluator(self.context, self.speed).outlet_share
        return self._get_obs(), self._get_info()

    def step(self, action):
        if self.context is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action = {action!r} is outside the action space "
                             f"{{0..{self.action_space.n - 1}}}")
        d_speed, d_infeed = self.config.decode(int(action))
        before = (self.speed, self.context.infeed_rate)
        self.speed = self.config.snap(self.speed + d_speed)
        if d_infeed:
            rate = self.config.snap_infeed(self.context.infeed_rate + d_infeed)
            self.context = dataclasses.replace(self.context, infeed_rate=rate)
        self.last = self.evaluator(self.context, self.speed)
        self.observed_share = self.last.outlet_share
        self.steps += 1
        terminated = self.last.success and self.config.end_at_success
        truncated = (not terminated) and self.steps >= self.config.max_steps
        moved = (self.speed, self.context.infeed_rate) != before
        reward = float(self.last.reward) - (self.config.change_cost if moved else 0.0)
        return self._get_obs(), reward, terminated, truncated, self._get_info()

    def outcome(self, speed: float) -> StepOutcome:
        """The scored outcome of the current context at ``speed`` (cached; no env step)."""
        return self.evaluator(self.context, self.config.snap(speed))


@dataclass(frozen=True)
class EnvFactory:
    """Picklable factory of :class:`BucketElevatorEnv` for worker processes."""

    measure: MeasureFn
    masks: MasksFn
    contexts: ContextSampler
    config: EnvConfig = field(default_factory=EnvConfig)

    def __call__(self) -> BucketElevatorEnv:
        return BucketElevatorEnv(self.measure, self.masks, self.contexts, self.config)
