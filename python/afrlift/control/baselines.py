"""Baselines beside the agent: what a brute-force sweep and a direct 1-D search find.

* :func:`brute_force_sweep` scores every speed of the grid: the true optimum of the simulation.
  The optimum is the speed of the highest outlet share m_o / m_i, the lowest such speed on ties
  (the most material into the chute, then the least speed): what a brute-force search over the
  speed maximises, as the direct search below does, and what the article's preference for low
  speeds stands in for ("a greater amount of material was transported at the outlet ... at lower
  speed values"). Beside it, ``lowest_success_speed`` is the lowest speed that reaches Eq. (1)'s
  success (m_o >= 0.95 m_i). That one cannot serve as the agent's target: an episode ends at its
  first success, so an agent coming down from above a success band stops within one action of
  the band's top, whatever its policy, and a wood band here is 0.5 m/s wide (docs/control.md).
* :func:`golden_section_search` finds the maximum of the outlet share (or the Eq. (1) reward) over
  the grid with a golden-section search on grid indices, assuming one peak, and stops at the
  first success when ``stop_at_success``.

Both go through a :class:`~afrlift.control.state_evaluator.StateEvaluator` and report how many distinct
states (simulations, if not cached) they needed.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Sequence

import numpy as np

from afrlift.control.context import ElevatorContext
from afrlift.control.state_evaluator import StateEvaluator, StepOutcome

INV_PHI = (math.sqrt(5.0) - 1.0) / 2.0


@dataclass(frozen=True)
class SweepResult:
    """Every grid speed scored: speeds [m/s], outlet shares, rewards, success flags (all (n,)),
    the optimum speed and its outlet share (the highest outlet share, lowest speed on ties), the
    number of simulations (n) and the lowest successful speed (NaN if none succeeds)."""

    context: dict
    speeds: np.ndarray
    outlet_share: np.ndarray
    reward: np.ndarray
    success: np.ndarray
    optimum_speed: float
    optimum_share: float
    n_simulations: int
    lowest_success_speed: float = float("nan")

    def to_dict(self) -> dict:
        d = asdict(self)
        for k in ("speeds", "outlet_share", "reward", "success"):
            d[k] = np.asarray(d[k]).tolist()
        return d


@dataclass(frozen=True)
class SearchResult:
    """A direct search's answer: best speed [m/s], its outlet share and reward, success flag,
    simulations used, and the speeds in the order they were evaluated."""

    context: dict
    best_speed: float
    best_share: float
    best_reward: float
    success: bool
    n_simulations: int
    history: tuple[float, ...]

    def to_dict(self) -> dict:
        d = asdict(self)
        d["history"] = list(self.history)
        return d


def _check_grid(speeds: Sequence[float]) -> np.ndarray:
    s = np.asarray(sorted(float(v) for v in speeds))
    if s.size < 1 or not np.all(np.isfinite(s)) or np.any(s <= 0):
        raise ValueError(f"speeds = {list(speeds)!r} must be a non-empty list of positive speeds [m/s]")
    return s


def brute_force_sweep(evaluator: StateEvaluator, context: ElevatorContext,
                      speeds: Sequence[float]) -> SweepResult:
    """Score every speed; see the module docstring for the optimum's definition."""
    s = _check_grid(speeds)
    outs = [evaluator(context, float(v)) for v in s]
    share = np.array([o.outlet_share for o in outs])
    reward = np.array([o.reward for o in outs])
    success = np.array([o.success for o in outs])
    best = int(np.flatnonzero(share == share.max())[0])
    lowest = float(s[np.flatnonzero(success)[0]]) if success.any() else float("nan")
    return SweepResult(context=context.to_dict(), speeds=s, outlet_share=share, reward=reward,
                       success=success, optimum_speed=float(s[best]), optimum_share=float(share[best]),
                       n_simulations=len(s), lowest_success_speed=lowest)


def golden_section_search(evaluator: StateEvaluator, context: ElevatorContext,
                          speeds: Sequence[float], objective: str = "outlet_share",
                          stop_at_success: bool = True) -> SearchResult:
    """Golden-section search for the maximum of ``objective`` ('outlet_share' or 'reward')
    over the grid ``speeds`` (ascending after sorting)."""
    if objective not in ("outlet_share", "reward"):
        raise ValueError(f"objective = {objective!r}; allowed: 'outlet_share', 'reward'")
    s = _check_grid(speeds)
    seen: dict[int, StepOutcome] = {}
    history: list[float] = []

    def f(i: int) -> float:
        if i not in seen:
            seen[i] = evaluator(context, float(s[i]))
            history.append(float(s[i]))
        o = seen[i]
        return o.outlet_share if objective == "outlet_share" else o.reward

    def done() -> bool:
        return stop_at_success and any(o.success for o in seen.values())

    a, b = 0, len(s) - 1
    while b - a > 2 and not done():
        c = b - int(round(INV_PHI * (b - a)))
        d = a + int(round(INV_PHI * (b - a)))
        if c >= d:
            c, d = (a + b) // 2, (a + b) // 2 + 1
        if f(c) >= f(d):
            b = d
        else:
            a = c
    if not done():
        for i in range(a, b + 1):
            f(i)
            if done():
                break
    succ = [i for i, o in seen.items() if o.success]
    if succ:
        best = min(succ)
    else:
        best = max(seen, key=lambda i: (f(i), -i))
    o = seen[best]
    return SearchResult(context=context.to_dict(), best_speed=float(s[best]),
                        best_share=o.outlet_share, best_reward=o.reward, success=o.success,
                        n_simulations=len(seen), history=tuple(history))
