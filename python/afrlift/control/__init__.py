"""Belt-speed control (article Sections 2.2.1-2.2.7, 3.2): Gymnasium environment, actor-critic
network, A3C across processes, greedy evaluation, baselines and plots.

Importing this package registers the environment id ``afrlift/BucketElevator-v0``:
``gymnasium.make`` of it with no arguments is the laptop wood case behind the outcome store
(:mod:`afrlift.control.factory`); :func:`make_env` builds the same from a
:class:`BucketElevatorConfig`.
"""
from gymnasium.envs.registration import register, registry

from afrlift.control.context import (MATERIALS, PSD_RADII, DirichletContexts, DiscreteContexts,
                                     ElevatorContext)
from afrlift.control.env import BucketElevatorEnv, EnvConfig, EnvFactory
from afrlift.control.factory import BucketElevatorConfig, make_env
from afrlift.control.state_evaluator import StateEvaluator, StepOutcome

ENV_ID = "afrlift/BucketElevator-v0"

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="afrlift.control.factory:make_bucket_elevator")

__all__ = ["ENV_ID", "MATERIALS", "PSD_RADII", "BucketElevatorConfig", "BucketElevatorEnv",
           "DirichletContexts", "make_env",
           "DiscreteContexts", "ElevatorContext", "EnvConfig", "EnvFactory", "StateEvaluator",
           "StepOutcome"]
