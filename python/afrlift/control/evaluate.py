"""Greedy evaluation of a trained agent (article Section 3.2.2) and its comparison with the
baselines.

The agent takes the most probable action of its policy at every step. Scenarios: the article's
Table 4 (wood, PSD 21/17/62 %, start 1.8 m/s; paper, PSD 43/5/52 %, start 1.0 m/s) and seeded
random ones whose PSDs are held out from training (:func:`random_scenarios`).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Callable, Sequence

import numpy as np

from afrlift.control.baselines import SearchResult, SweepResult
from afrlift.control.context import MATERIALS, DirichletContexts, ElevatorContext
from afrlift.control.cycles import Revisit, first_revisit
from afrlift.control.net import ActorCritic


@dataclass(frozen=True)
class Scenario:
    """One evaluation episode's start: a context and a start speed [m/s]."""

    name: str
    context: ElevatorContext
    start_speed: float

    def to_dict(self) -> dict:
        return {"name": self.name, "context": self.context.to_dict(), "start_speed": self.start_speed}

    @classmethod
    def from_dict(cls, d: dict) -> "Scenario":
        return cls(d["name"], ElevatorContext.from_dict(d["context"]), float(d["start_speed"]))


def table4_scenarios(infeed_rate: float = 0.5) -> list[Scenario]:
    """The article's Table 4 test cases."""
    return [Scenario("table4_wood", ElevatorContext("wood", (0.21, 0.17, 0.62), infeed_rate), 1.8),
            Scenario("table4_paper", ElevatorContext("paper", (0.43, 0.05, 0.52), infeed_rate), 1.0)]


def random_scenarios(n: int = 20, seed: int = 0, exclude_psds: Sequence[Sequence[float]] = (),
                     materials: Sequence[str] = MATERIALS, speeds: Sequence[float] | None = None,
                     min_distance: float = 0.05, resolution: float = 0.01,
                     infeed_rate: float = 0.5) -> list[Scenario]:
    """``n`` seeded scenarios: material uniform, PSD from a flat Dirichlet on a ``resolution``
    grid at least ``min_distance`` (largest fraction difference) from every PSD in
    ``exclude_psds`` (the training PSDs), start speed uniform over ``speeds`` (default: the
    0.05 m/s grid over 0.5-2.0 m/s)."""
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"n = {n!r} must be an integer >= 1")
    rng = np.random.default_rng(seed)
    sampler = DirichletContexts(materials=tuple(materials), resolution=resolution,
                                infeed_rate=infeed_rate,
                                exclude=tuple(tuple(float(v) for v in p) for p in exclude_psds),
                                min_distance=min_distance)
    grid = np.round(np.arange(0.5, 2.0 + 1e-9, 0.05), 6) if speeds is None else np.asarray(speeds)
    out = []
    for k in range(n):
        ctx = sampler.sample(rng)
        out.append(Scenario(f"random_{k:02d}", ctx, float(grid[int(rng.integers(len(grid)))])))
    return out


@dataclass
class EpisodeTrace:
    """One greedy episode. Arrays indexed by step, index 0 = the start state (before any action):
    speeds [m/s], m_i, m_o [kg per bucket], outlet_share, share (window, outside red), reward
    (nan at index 0), branch; ``actions`` has one entry fewer."""

    scenario: Scenario
    speeds: list[float] = field(default_factory=list)
    m_i: list[float] = field(default_factory=list)
    m_o: list[float] = field(default_factory=list)
    outlet_share: list[float] = field(default_factory=list)
    share: list[float] = field(default_factory=list)
    reward: list[float] = field(default_factory=list)
    branch: list[str] = field(default_factory=list)
    actions: list[int] = field(default_factory=list)
    record_keys: list[str] = field(default_factory=list)
    success: bool = False
    infeed_rates: list[float] = field(default_factory=list)
    """Infeed rate [m/s] per recorded state (changes only in the env's two-action mode)."""
    cycle: list = field(default_factory=list)
    """States of the loop the greedy policy fell into without success (:mod:`cycles`): speeds
    [m/s], or (speed, infeed) pairs in the two-action mode; empty when there is none."""
    cycle_start: int = -1
    """Step at which the loop was first entered (-1: no cycle)."""
    mass_flow: list[float] = field(default_factory=list)
    """Delivered mass flow into the chute [kg/s] per recorded state (NaN: record without request)."""

    @property
    def steps(self) -> int:
        return len(self.actions)

    @property
    def cycled(self) -> bool:
        """True when the policy revisited a state that is not a success (a failure)."""
        return bool(self.cycle)

    @property
    def cycle_text(self) -> str:
        """The loop as text, e.g. ``0.5 -> 0.75 -> 0.5`` (m/s); empty without a cycle."""
        if not self.cycle:
            return ""
        fmt = (lambda s: f"{s[0]:.2f}/{s[1]:.2f}") if isinstance(self.cycle[0], (tuple, list)) \
            else (lambda s: f"{s:.2f}")
        return Revisit(self.cycle_start, len(self.cycle), tuple(self.cycle)).describe(fmt)

    @property
    def failure(self) -> str:
        """Why the episode failed: "" (success), "cycle" or "no success" (truncated)."""
        if self.success:
            return ""
        return "cycle" if self.cycled else "no success"

    @property
    def final_speed(self) -> float:
        return self.speeds[-1]

    def to_dict(self) -> dict:
        d = asdict(self)
        d["scenario"] = self.scenario.to_dict()
        d["steps"] = self.steps
        d["cycle"] = [list(c) if isinstance(c, tuple) else c for c in self.cycle]
        d["failure"] = self.failure
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "EpisodeTrace":
        names = {f.name for f in fields(cls)} - {"scenario"}
        return cls(Scenario.from_dict(d["scenario"]), **{k: d[k] for k in names if k in d})


def _add(trace: EpisodeTrace, outcome, reward: float) -> None:
    trace.speeds.append(outcome.speed)
    trace.m_i.append(outcome.m_i)
    trace.m_o.append(outcome.m_o)
    trace.outlet_share.append(outcome.outlet_share)
    trace.share.append(outcome.terms.share)
    trace.reward.append(reward)
    trace.branch.append(outcome.terms.branch)
    trace.record_keys.append(outcome.record_key)
    trace.mass_flow.append(float(outcome.mass_flow))


def _state(base) -> tuple[float, float]:
    """The env's controlled state: (belt speed, infeed rate) [m/s], rounded for comparison."""
    return round(float(base.speed), 6), round(float(base.context.infeed_rate), 6)


def _mark_cycle(trace: EpisodeTrace, states: list, two_action: bool) -> None:
    """Record the first revisit of a state that is not a success as the trace's cycle."""
    rev = first_revisit(states)
    if rev is None or trace.success:
        return
    trace.cycle = list(rev.states) if two_action else [s[0] for s in rev.states]
    trace.cycle_start = rev.start


StopRule = Callable[[EpisodeTrace, list, list, bool, bool], bool]
"""``stop(trace, states, successes, terminated, truncated)``: after each step, True ends the
episode (having set ``trace.success`` and any cycle); ``states`` are the (speed, infeed) pairs
visited, ``successes`` whether each was feasible (both from the start state when measured)."""


def play_greedy(model: ActorCritic, env, scenario: Scenario, stop: StopRule, options: dict | None = None,
                measure_start: bool = True) -> EpisodeTrace:
    """The greedy loop of both modes: reset ``env`` to ``scenario`` (``options`` added to the
    reset's), measure the start state when ``measure_start``, then take the most probable action
    until ``stop`` ends the episode."""
    base = env.unwrapped
    obs, info = env.reset(options={"context": scenario.context, "speed": scenario.start_speed,
                                   **(options or {})})
    trace = EpisodeTrace(scenario)
    states, successes = [_state(base)], []
    if measure_start:
        start = base.outcome(info["speed"])
        _add(trace, start, float("nan"))
        trace.infeed_rates.append(states[-1][1])
        successes.append(start.success)
    while True:
        action = model.greedy(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        trace.actions.append(action)
        _add(trace, base.last, float(reward))
        states.append(_state(base))
        successes.append(base.last.success)
        trace.infeed_rates.append(states[-1][1])
        if stop(trace, states, successes, terminated, truncated):
            return trace


def _at_episode_end(trace: EpisodeTrace, states: list, successes: list, terminated: bool,
                    truncated: bool) -> bool:
    """The article's episode: success is reaching +2 (terminated); a truncated episode that
    revisited a failing state is named as a cycle."""
    if terminated or truncated:
        trace.success = bool(terminated)
        _mark_cycle(trace, states, two_action=False)
        return True
    return False


def run_greedy(model: ActorCritic, env, scenario: Scenario, measure_start: bool = True) -> EpisodeTrace:
    """Play one greedy episode of ``scenario`` in ``env`` (a BucketElevatorEnv, possibly
    wrapped); the start state is measured too when ``measure_start`` (for Figs. 23/25)."""
    return play_greedy(model, env, scenario, _at_episode_end, measure_start=measure_start)


def evaluate(model: ActorCritic, env, scenarios: Sequence[Scenario]) -> list[EpisodeTrace]:
    """Greedy traces of every scenario."""
    model.eval()
    return [run_greedy(model, env, sc) for sc in scenarios]


def comparison_rows(traces: Sequence[EpisodeTrace], sweeps: Sequence[SweepResult],
                    searches: Sequence[SearchResult] = (), agent_step: float = 0.25,
                    smallest_step: float | None = None) -> list[dict]:
    """One row per scenario: the agent's final speed and outlet share beside the sweep optimum
    (its highest outlet share) and the direct search. ``within_one_step``: |final - optimum| <=
    ``agent_step`` [m/s], the largest speed change of the action set, i.e. the optimum is one
    action away; ``within_smallest_step`` (with ``smallest_step``): the same with the smallest
    change; ``within_one_step_of_lowest_success``: as ``within_one_step``, measured from the
    sweep's lowest successful speed (False where none succeeds)."""
    if len(sweeps) != len(traces) or (searches and len(searches) != len(traces)):
        raise ValueError(f"need one sweep (and search) per trace: {len(traces)} traces, "
                         f"{len(sweeps)} sweeps, {len(searches)} searches")
    rows = []
    for k, (tr, sw) in enumerate(zip(traces, sweeps)):
        err = abs(tr.final_speed - sw.optimum_speed)
        row = {"scenario": tr.scenario.name, "material": tr.scenario.context.material,
               "psd": "/".join(f"{100 * p:.0f}" for p in tr.scenario.context.psd),
               "start_speed": tr.scenario.start_speed, "final_speed": tr.final_speed,
               "agent_success": tr.success, "agent_steps": tr.steps,
               "agent_cycle": tr.cycled, "agent_cycle_states": tr.cycle_text,
               "agent_failure": tr.failure,
               "agent_outlet_share": tr.outlet_share[-1],
               "agent_simulations": len(set(np.round(tr.speeds, 6))),
               "sweep_optimum_speed": sw.optimum_speed, "sweep_optimum_share": sw.optimum_share,
               "sweep_simulations": sw.n_simulations,
               "sweep_lowest_success_speed": sw.lowest_success_speed,
               "abs_error_speed": err,
               "within_one_step": err <= agent_step + 1e-9,
               "within_one_step_of_lowest_success":
                   bool(abs(tr.final_speed - sw.lowest_success_speed) <= agent_step + 1e-9)}
        if smallest_step is not None:
            row["within_smallest_step"] = err <= smallest_step + 1e-9
        if searches:
            se = searches[k]
            row.update(search_speed=se.best_speed, search_share=se.best_share,
                       search_success=se.success, search_simulations=se.n_simulations)
        rows.append(row)
    return rows
