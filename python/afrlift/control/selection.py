"""Model selection: which of a training's snapshots the evaluation plays.

A3C's greedy policy moves about from one snapshot to the next (two Hogwild workers, a policy
kept soft by the entropy bonus): the weights a training ends on can circle where those of a few
thousand episodes before held the best state. As a segmenter keeps its best epoch, the agent
stage can keep its best snapshot (``A3CConfig.snapshot_every``), scored greedily on the
*training* contexts only (:func:`greedy_score_2d`), never on the evaluation's scenarios.

The score of the two-action mode is the share of validation episodes, one from each speed of
the grid at each training context's infeed rate, that end at a feasible hold (outlet share
``>= success_ratio``) delivering at least ``1 - tolerance`` of the best feasible mass flow of
that context's speed x infeed grid: the evaluation's goal, on what the agent trained on.
"""
from __future__ import annotations

import pathlib
import re
from typing import Callable, Sequence

import numpy as np

_SNAPSHOT = re.compile(r"episode_(\d+)\.pt$")


def snapshot_paths(run_dir: str | pathlib.Path) -> list[pathlib.Path]:
    """``run_dir/snapshots/episode_<n>.pt``, in the order of n."""
    folder = pathlib.Path(run_dir) / "snapshots"
    found = [(int(m.group(1)), p) for p in folder.glob("episode_*.pt")
             if (m := _SNAPSHOT.search(p.name))]
    return [p for _, p in sorted(found)]


def snapshot_episode(path: str | pathlib.Path) -> int:
    m = _SNAPSHOT.search(pathlib.Path(path).name)
    if m is None:
        raise ValueError(f"snapshot {path} is not named episode_<n>.pt")
    return int(m.group(1))


class GreedyValidation2D:
    """The validation of the module docstring as a callable ``score(model) -> float``: each
    context's best feasible flow on its grid is found once, then every model is played from
    each start speed at the context's infeed rate."""

    def __init__(self, env, contexts: Sequence, speeds: Sequence[float], rates: Sequence[float],
                 success_ratio: float = 0.95, tolerance: float = 0.10) -> None:
        from afrlift.control.baselines_2d import brute_force_sweep_2d
        if len(contexts) == 0 or len(speeds) == 0:
            raise ValueError(f"greedy_score_2d needs contexts and speeds, got {len(contexts)} "
                             f"contexts and {len(speeds)} speeds")
        self.env, self.contexts, self.speeds = env, list(contexts), [float(v) for v in speeds]
        self.success_ratio, self.tolerance = success_ratio, tolerance
        evaluator = env.unwrapped.evaluator
        self.best = [brute_force_sweep_2d(evaluator, ctx, speeds, rates).best_mass_flow
                     for ctx in self.contexts]

    def __call__(self, model) -> float:
        from afrlift.control.evaluate import Scenario
        from afrlift.control.evaluate_2d import run_greedy_2d
        met = []
        for k, (ctx, best) in enumerate(zip(self.contexts, self.best)):
            for v in self.speeds:
                tr = run_greedy_2d(model, self.env, Scenario(f"validation_{k}", ctx, v))
                met.append(bool(tr.success and tr.outlet_share[-1] >= self.success_ratio
                                and np.isfinite(best)
                                and tr.mass_flow[-1] >= (1 - self.tolerance) * best))
        return float(np.mean(met))


def greedy_score_2d(model, env, contexts: Sequence, speeds: Sequence[float],
                    rates: Sequence[float], success_ratio: float = 0.95,
                    tolerance: float = 0.10) -> float:
    """Share of greedy episodes (each context x each start speed, at the context's infeed
    rate) that meet the goal on the context's own speed x infeed grid (see the module)."""
    return GreedyValidation2D(env, contexts, speeds, rates, success_ratio, tolerance)(model)


def select_snapshot(paths: Sequence[pathlib.Path], load: Callable, score: Callable
                    ) -> tuple[pathlib.Path, list[dict]]:
    """The snapshot of the highest ``score(load(path))`` (the later one of equal scores: it has
    trained longer) and every snapshot's score, as ``[{"episode", "path", "score"}]``."""
    if not paths:
        raise ValueError("select_snapshot needs at least one snapshot")
    scores = []
    for p in paths:
        model = load(p)
        model.eval()
        scores.append({"episode": snapshot_episode(p), "path": str(p), "score": float(score(model))})
    best = max(range(len(scores)), key=lambda k: (scores[k]["score"], k))
    return pathlib.Path(paths[best]), scores
