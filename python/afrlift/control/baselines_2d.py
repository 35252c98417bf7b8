"""Baselines of the two-action problem (belt speed x infeed rate): a 2-D brute-force sweep and a
2-D pattern search.

The objective is the delivered mass flow into the chute [kg/s] subject to m_o >= 0.95 m_i
(Eq. 1's success). Operating points rank lexicographically by :func:`rank`: every feasible
point above every infeasible one; feasible points by delivered mass flow (then by outlet
share); infeasible points by outlet share, the direction a search should move in.

* :func:`brute_force_sweep_2d` scores every (speed, infeed) of a grid: the true best feasible
  point of the simulation on that grid, and the front the agent trades on.
* :func:`pattern_search_2d` is a compass search on grid indices (Hooke-Jeeves' exploratory
  moves without the pattern move): from a start point it tries one step up and down each axis,
  moves to the best improving neighbour, and halves the steps when none improves, until both
  are below one grid cell. It assumes nothing about the shape but finds a local best only.

Both go through a :class:`~afrlift.control.state_evaluator.StateEvaluator` (the same scores as the
agent's) and count the distinct states they needed (simulations, if not cached).
"""
from __future__ import annotations

import dataclasses
from dataclasses import asdict, dataclass
from typing import Sequence

import numpy as np

from afrlift.control.context import ElevatorContext
from afrlift.control.state_evaluator import StateEvaluator, StepOutcome


def rank(outcome: StepOutcome) -> tuple:
    """Sort key of an operating point: (feasible, mass flow if feasible else outlet share,
    outlet share)."""
    if outcome.success:
        return (True, outcome.mass_flow, outcome.outlet_share)
    return (False, outcome.outlet_share, 0.0)


def _grid(name: str, values: Sequence[float]) -> np.ndarray:
    g = np.asarray(sorted(float(v) for v in values))
    if g.size < 1 or not np.all(np.isfinite(g)) or np.any(g <= 0) or len(set(g)) != g.size:
        raise ValueError(f"{name} = {list(values)!r} must be a non-empty list of distinct positive "
                         f"values [m/s]")
    return g


def _at(context: ElevatorContext, infeed_rate: float) -> ElevatorContext:
    return dataclasses.replace(context, infeed_rate=float(infeed_rate))


def _check_flow(o: StepOutcome) -> StepOutcome:
    if not np.isfinite(o.mass_flow):
        raise ValueError(f"record {o.record_key!r} has no delivered mass flow (no measurement "
                         f"request in its config); the 2-D baselines need records from the store")
    return o


@dataclass(frozen=True)
class Sweep2DResult:
    """Every (infeed, speed) of a grid scored: arrays of shape (len(infeed_rates), len(speeds))
    of outlet share, delivered mass flow [kg/s] and success; the best feasible point (NaN where
    nothing is feasible) and the number of simulations (the grid's size)."""

    context: dict
    speeds: np.ndarray
    infeed_rates: np.ndarray
    outlet_share: np.ndarray
    mass_flow: np.ndarray
    success: np.ndarray
    best_speed: float
    best_infeed_rate: float
    best_mass_flow: float
    best_share: float
    n_simulations: int

    def to_dict(self) -> dict:
        d = asdict(self)
        for k in ("speeds", "infeed_rates", "outlet_share", "mass_flow", "success"):
            d[k] = np.asarray(d[k]).tolist()
        return d


@dataclass(frozen=True)
class Search2DResult:
    """A 2-D search's answer: the best point it saw by :func:`rank`, whether it is feasible,
    the simulations used and the (speed, infeed) points in the order they were evaluated."""

    context: dict
    best_speed: float
    best_infeed_rate: float
    best_mass_flow: float
    best_share: float
    success: bool
    n_simulations: int
    history: tuple[tuple[float, float], ...]

    def to_dict(self) -> dict:
        d = asdict(self)
        d["history"] = [list(h) for h in self.history]
        return d


def brute_force_sweep_2d(evaluator: StateEvaluator, context: ElevatorContext,
                         speeds: Sequence[float], infeed_rates: Sequence[float]) -> Sweep2DResult:
    """Score every (infeed, speed) of the grid; the best feasible point by :func:`rank`."""
    s, f = _grid("speeds", speeds), _grid("infeed_rates", infeed_rates)
    outs = [[_check_flow(evaluator(_at(context, r), float(v))) for v in s] for r in f]
    share = np.array([[o.outlet_share for o in row] for row in outs])
    flow = np.array([[o.mass_flow for o in row] for row in outs])
    success = np.array([[o.success for o in row] for row in outs])
    best = max(((i, j) for i in range(f.size) for j in range(s.size)),
               key=lambda ij: (rank(outs[ij[0]][ij[1]]), -ij[1], -ij[0]))
    o = outs[best[0]][best[1]]
    feasible = bool(o.success)
    return Sweep2DResult(context=context.to_dict(), speeds=s, infeed_rates=f, outlet_share=share,
                         mass_flow=flow, success=success,
                         best_speed=float(s[best[1]]) if feasible else float("nan"),
                         best_infeed_rate=float(f[best[0]]) if feasible else float("nan"),
                         best_mass_flow=float(o.mass_flow) if feasible else float("nan"),
                         best_share=float(o.outlet_share) if feasible else float("nan"),
                         n_simulations=int(s.size * f.size))


def pattern_search_2d(evaluator: StateEvaluator, context: ElevatorContext,
                      speeds: Sequence[float], infeed_rates: Sequence[float],
                      start: tuple[float, float] | None = None) -> Search2DResult:
    """Compass search over the (speed, infeed) grid from ``start`` (speed, infeed) [m/s], the
    grid's middle when None; initial steps a quarter of the speed axis and half the infeed
    axis (at least one cell)."""
    s, f = _grid("speeds", speeds), _grid("infeed_rates", infeed_rates)
    if start is None:
        x = (s.size // 2, f.size // 2)
    else:
        x = (int(np.argmin(np.abs(s - float(start[0])))), int(np.argmin(np.abs(f - float(start[1])))))
    seen: dict[tuple[int, int], StepOutcome] = {}
    history: list[tuple[float, float]] = []

    def score(p: tuple[int, int]) -> tuple:
        if p not in seen:
            seen[p] = _check_flow(evaluator(_at(context, f[p[1]]), float(s[p[0]])))
            history.append((float(s[p[0]]), float(f[p[1]])))
        return rank(seen[p])

    steps = [max(1, s.size // 4), max(1, f.size // 2)]
    best = score(x)
    while True:
        moves = []
        for axis in (0, 1):
            for sign in (-1, 1):
                q = list(x)
                q[axis] = min(max(q[axis] + sign * steps[axis], 0), (s.size, f.size)[axis] - 1)
                if tuple(q) != x:
                    moves.append(tuple(q))
        scored = [(score(q), q) for q in moves]
        better = [sq for sq in scored if sq[0] > best]
        if better:
            best, x = max(better, key=lambda sq: sq[0])
            continue
        if steps == [1, 1]:
            break
        steps = [max(1, steps[0] // 2), max(1, steps[1] // 2)]
    o = seen[x]
    return Search2DResult(context=context.to_dict(), best_speed=float(s[x[0]]),
                          best_infeed_rate=float(f[x[1]]), best_mass_flow=float(o.mass_flow),
                          best_share=float(o.outlet_share), success=bool(o.success),
                          n_simulations=len(seen), history=tuple(history))
