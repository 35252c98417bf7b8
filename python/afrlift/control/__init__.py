"""Belt-speed control (article Sections 2.2.1-2.2.7, 3.2): Gymnasium environment, actor-critic
network, A3C across processes, greedy evaluation, baselines and plots.

Importing this package registers the environment id ``afrlift/BucketElevator-v0``.
"""
from gymnasium.envs.registration import register, registry

from afrlift.control.context import (MATERIALS, PSD_RADII, DirichletContexts, DiscreteContexts,
                                     ElevatorContext)
from afrlift.control.env import BucketElevatorEnv, EnvConfig, EnvFactory
from afrlift.control.state_evaluator import StateEvaluator, StepOutcome

ENV_ID = "afrlift/BucketElevator-v0"

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="afrlift.control.env:BucketElevatorEnv")

__all__ = ["ENV_ID", "MATERIALS", "PSD_RADII", "BucketElevatorEnv", "DirichletContexts",
           "DiscreteContexts", "ElevatorContext", "EnvConfig", "EnvFactory", "StateEvaluator",
           "StepOutcome"]
