"""A3C hyperparameters (article Table 2) as one frozen dataclass, apart from the torch code.

Kept out of :mod:`afrlift.control.a3c` so that reading or validating a configuration (the Hydra
app's schema, ``--help``) does not import torch.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass


LR_SCHEDULES = ("constant", "linear")


def scheduled_lr(lr: float, schedule: str, episode: int, episodes: int) -> float:
    """The learning rate of an update in a worker's ``episode`` (0-based) of its ``episodes``:
    ``lr`` throughout ('constant'), or falling linearly to 0 at the end of the budget
    ('linear'; the last episode's updates use lr / episodes)."""
    if schedule == "constant" or episodes <= 0:
        return lr
    return lr * max(0.0, 1.0 - episode / episodes)


@dataclass(frozen=True)
class A3CConfig:
    """A3C hyperparameters (defaults: the article's Table 2 where it gives a value)."""

    processes: int = 10
    """Worker processes, each with its own environment (Table 2: 10)."""
    episodes_per_process: int = 22
    """Episode budget of each worker (Table 2: 22; 220 episodes in all)."""
    max_steps: int = 25
    """Steps per episode at most (Table 2: 25); the env's own limit applies too."""
    lr: float = 1e-3
    """Adam learning rate (Table 2)."""
    lr_schedule: str = "constant"
    """'constant' (the article's), or 'linear': each worker anneals its updates' learning rate
    from ``lr`` to 0 over its episode budget (Mnih et al. 2016's A3C), so that the policy
    training ends on is not the last few large steps' noise."""
    gamma: float = 0.99
    """Discount factor (Table 2)."""
    n_steps: int = 10
    """Steps per update; returns are bootstrapped with V(s') (1 = the article's Eq. 4)."""
    entropy_coef: float = 0.3
    """Weight of the policy-entropy bonus. Large because Eq. (1) pays up to -2 per step, so
    advantages reach tens; at 0.01-0.1 the softmax saturated and training collapsed."""
    value_coef: float = 0.5
    """Weight of the value loss in the total loss."""
    max_grad_norm: float = 5.0
    """Gradient clipping (L2 norm of the worker's gradient) before transfer."""
    hidden: int = 32
    """Hidden neurons per layer (Table 2: 32, two layers)."""
    seed: int = 0
    """Base seed; worker k uses seed + k."""
    snapshot_every: int = 0
    """Also keep the shared weights every this many finished episodes (all workers together)
    in ``snapshots/episode_<n>.pt``, for model selection (:mod:`afrlift.control.selection`);
    0: none. Training itself is unchanged."""
    trainings: int = 1
    """Independent trainings, of seeds ``seed``, ``seed + 1``, ...: with ``snapshot_every`` the
    agent stage plays the best snapshot of them all (a training that went wrong from the start
    has no good snapshot to select). The trainer runs one; the agent stage runs them in turn."""
    checkpoint_every: int = 10
    """Checkpoint after this many finished episodes (all workers together); always at the end."""
    max_restarts: int = 3
    """Replacements allowed per rank before training fails."""
    start_method: str = "spawn"
    """torch.multiprocessing start method: 'spawn', 'forkserver' or 'fork'."""
    lock_timeout_s: float = 5.0
    """After a worker dies, the update lock still held this long [s] is taken to be the dead
    worker's and released (a gradient transfer + Adam step takes well under a millisecond)."""
    log_every_step: bool = True
    """Write one steps.csv row per environment step."""
    run_name: str = ""
    """Name of the run (computed at start when empty: a3c_seed<seed>_<time>)."""
    tensorboard: bool = False
    """Also write TensorBoard scalars (episode return, recent success rate, losses; step = global
    episode) under ``<run_dir>/tensorboard``; needs the optional 'tensorboard' package."""

    def __post_init__(self) -> None:
        ints = {"processes": (1, 1024), "episodes_per_process": (0, 10**7), "max_steps": (1, 10**5),
                "n_steps": (1, 10**5), "hidden": (1, 4096), "seed": (0, 2**31 - 1),
                "checkpoint_every": (1, 10**7), "snapshot_every": (0, 10**7), "trainings": (1, 1000), "max_restarts": (0, 1000)}
        for name, (lo, hi) in ints.items():
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or not lo <= v <= hi:
                raise ValueError(f"A3CConfig.{name} = {v!r} must be an integer in [{lo}, {hi}]")
        floats = {"lr": (0.0, 1.0), "gamma": (0.0, 1.0), "entropy_coef": (0.0, 10.0),
                  "value_coef": (0.0, 100.0), "max_grad_norm": (0.0, 1e6),
                  "lock_timeout_s": (0.01, 3600.0)}
        for name, (lo, hi) in floats.items():
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or not lo <= v <= hi:
                raise ValueError(f"A3CConfig.{name} = {v!r} is outside the allowed range "
                                 f"[{lo}, {hi}]")
        if self.lr <= 0 or self.max_grad_norm <= 0:
            raise ValueError(f"A3CConfig.lr = {self.lr!r} and max_grad_norm = "
                             f"{self.max_grad_norm!r} must be > 0")
        if self.seed + self.trainings - 1 > 2**31 - 1:
            raise ValueError(f"A3CConfig.seed = {self.seed!r} with trainings = {self.trainings!r}: "
                             f"the last training's seed must be <= 2**31 - 1")
        if self.lr_schedule not in LR_SCHEDULES:
            raise ValueError(f"A3CConfig.lr_schedule = {self.lr_schedule!r}; allowed: "
                             f"{', '.join(repr(k) for k in LR_SCHEDULES)}")
        if self.start_method not in ("spawn", "forkserver", "fork"):
            raise ValueError(f"A3CConfig.start_method = {self.start_method!r}; allowed: "
                             f"'spawn', 'forkserver', 'fork'")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)
