"""A Stable-Baselines3 DQN on the same environment as A3C: an off-the-shelf agent beside ours.

Optional: ``pip install afrlift[sb3]``. DQN (Mnih et al. 2015, SB3's implementation) learns a
Q-network of the same shape as the A3C actor-critic's trunk (6 -> 32 -> 32 -> 5) from a replay
buffer, on one environment; its greedy policy is played on the evaluation scenarios exactly as
the A3C agent is (:func:`afrlift.control.evaluate.evaluate`), so both sit in one table.
``n_simulations`` counts the distinct states its training needed (simulations, if the outcome
store had none of them), the figure that makes two agents comparable in cost::

    from afrlift.control import make_env
    from afrlift.control.baselines_sb3 import DQNConfig, train_dqn
    from afrlift.control.evaluate import evaluate
    result = train_dqn(make_env, DQNConfig(total_timesteps=5000))
    traces = evaluate(result.policy, make_env(), scenarios)
"""
from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass
from typing import Callable

import gymnasium as gym
import numpy as np

SB3_MISSING = ("the DQN baseline needs Stable-Baselines3, which is not installed: "
               "pip install 'afrlift[sb3]' (or pip install stable-baselines3)")


def _sb3():
    try:
        import stable_baselines3
    except ImportError as exc:
        raise ImportError(SB3_MISSING) from exc
    return stable_baselines3


@dataclass(frozen=True)
class DQNConfig:
    """DQN hyperparameters (SB3's names); budgets in environment steps."""

    total_timesteps: int = 5000
    """Environment steps of training."""
    learning_rate: float = 1e-3
    """Adam learning rate (A3C's, Table 2)."""
    gamma: float = 0.99
    """Discount factor (Table 2)."""
    buffer_size: int = 10_000
    """Replay buffer transitions."""
    learning_starts: int = 200
    """Steps of random actions before the first update."""
    batch_size: int = 64
    """Transitions per gradient step."""
    train_freq: int = 1
    """Environment steps per gradient step."""
    target_update_interval: int = 250
    """Environment steps between target-network copies."""
    exploration_fraction: float = 0.4
    """Share of ``total_timesteps`` over which epsilon falls from 1 to its final value."""
    exploration_final_eps: float = 0.05
    """Final epsilon of the epsilon-greedy exploration."""
    hidden: int = 32
    """Neurons in each of the two hidden layers (A3C's, Table 2)."""
    seed: int = 0
    """Seed of SB3 (network, exploration, replay sampling) and of the environment's resets."""

    def __post_init__(self) -> None:
        ints = {"total_timesteps": (1, 10**8), "buffer_size": (1, 10**8),
                "learning_starts": (0, 10**8), "batch_size": (1, 10**6), "train_freq": (1, 10**6),
                "target_update_interval": (1, 10**8), "hidden": (1, 4096), "seed": (0, 2**31 - 1)}
        for name, (lo, hi) in ints.items():
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or not lo <= v <= hi:
                raise ValueError(f"DQNConfig.{name} = {v!r} must be an integer in [{lo}, {hi}]")
        floats = {"learning_rate": (0.0, 1.0), "gamma": (0.0, 1.0),
                  "exploration_fraction": (0.0, 1.0), "exploration_final_eps": (0.0, 1.0)}
        for name, (lo, hi) in floats.items():
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or not lo <= v <= hi:
                raise ValueError(f"DQNConfig.{name} = {v!r} is outside the allowed range "
                                 f"[{lo}, {hi}]")
        if self.learning_rate <= 0:
            raise ValueError(f"DQNConfig.learning_rate = {self.learning_rate!r} must be > 0")

    def to_dict(self) -> dict:
        return asdict(self)


class DQNPolicy:
    """The trained Q-network as the evaluation plays an agent: ``greedy(obs) -> action``."""

    def __init__(self, model) -> None:
        self.model = model

    def greedy(self, obs) -> int:
        action, _ = self.model.predict(np.asarray(obs, dtype=np.float32), deterministic=True)
        return int(action)

    def eval(self) -> "DQNPolicy":
        self.model.policy.set_training_mode(False)
        return self


@dataclass
class DQNResult:
    """A trained DQN: its policy, the training's cost and episodes."""

    policy: DQNPolicy
    config: DQNConfig
    n_simulations: int
    """Distinct (context, speed) states the training environment needed."""
    timesteps: int
    episodes: int
    successes: int
    """Training episodes that ended at the success reward (terminated)."""

    def summary(self) -> dict:
        return {"config": self.config.to_dict(), "n_simulations": self.n_simulations,
                "timesteps": self.timesteps, "episodes": self.episodes,
                "successes": self.successes}

    def save_weights(self, path: str | os.PathLike) -> None:
        """The Q-network's weights as a torch state dict (no pickled objects)."""
        import torch

        from afrlift._atomic import atomic_path
        with atomic_path(path) as tmp:
            torch.save(self.policy.model.policy.state_dict(), tmp)


def _build(env, config: DQNConfig, tensorboard_log: str | None = None):
    sb3 = _sb3()
    return sb3.DQN("MlpPolicy", env, tensorboard_log=tensorboard_log, learning_rate=config.learning_rate, gamma=config.gamma,
                   buffer_size=config.buffer_size, learning_starts=config.learning_starts,
                   batch_size=config.batch_size, train_freq=config.train_freq,
                   target_update_interval=config.target_update_interval,
                   exploration_fraction=config.exploration_fraction,
                   exploration_final_eps=config.exploration_final_eps,
                   policy_kwargs={"net_arch": [config.hidden, config.hidden]},
                   seed=config.seed, device="cpu", verbose=0)


class _EpisodeEnds(gym.Wrapper):
    """Counts the episodes the environment ended, and those that ended at success."""

    def __init__(self, env) -> None:
        super().__init__(env)
        self.episodes = 0
        self.successes = 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.successes += int(terminated)
        self.episodes += int(terminated or truncated)
        return obs, reward, terminated, truncated, info


def _tensorboard_dir(path) -> str | None:
    if path is None:
        return None
    try:
        import tensorboard  # noqa: F401  (SB3 writes through torch.utils.tensorboard)
    except ImportError as err:
        raise ImportError(f"train_dqn(tensorboard_dir={os.fspath(path)!r}) needs the 'tensorboard' "
                          "package: pip install 'afrlift[tensorboard]' (or pass tensorboard_dir=None)") from err
    return os.fspath(path)


def train_dqn(env_factory: Callable[[], object], config: DQNConfig = DQNConfig(),
              tensorboard_dir: str | os.PathLike | None = None) -> DQNResult:
    """Train SB3's DQN on one environment from ``env_factory()`` (a BucketElevatorEnv, possibly
    wrapped) for ``config.total_timesteps`` steps. ``tensorboard_dir``: SB3's own TensorBoard
    scalars (``rollout/ep_rew_mean``, ``rollout/exploration_rate``, ``train/loss``, ...) under
    ``tensorboard_dir/dqn_1`` (needs the 'tensorboard' package)."""
    if not isinstance(config, DQNConfig):
        raise ValueError(f"config must be a DQNConfig, got {config!r}")
    _sb3()
    env = _EpisodeEnds(env_factory())
    base = env.unwrapped
    model = _build(env, config, _tensorboard_dir(tensorboard_dir))
    model.learn(total_timesteps=config.total_timesteps, tb_log_name="dqn")
    return DQNResult(policy=DQNPolicy(model), config=config,
                     n_simulations=len(base.evaluator.distinct),
                     timesteps=int(model.num_timesteps), episodes=env.episodes,
                     successes=env.successes)


def load_dqn_policy(path: str | os.PathLike, env, config: DQNConfig = DQNConfig()) -> DQNPolicy:
    """A policy from :meth:`DQNResult.save_weights` (``weights_only`` load) on ``env``'s spaces."""
    import torch
    model = _build(env, config)
    model.policy.load_state_dict(torch.load(path, map_location="cpu", weights_only=True))
    return DQNPolicy(model)
