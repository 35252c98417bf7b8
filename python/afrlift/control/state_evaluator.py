"""A state evaluated: measure a speed (outcome store), get the masks, score Eq. (1).

:class:`StateEvaluator` is the single place where a (context, speed) becomes a reward. The
environment, the baselines and the evaluation all go through it, so they score states the same
way, and each keeps a count of the distinct states it needed (the simulations, if the outcome
store had none of them cached). Results are cached in memory per (context, speed): a repeated
state costs neither a store lookup nor a segmentation.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from afrlift.control.context import ElevatorContext
from afrlift.reward.config import RewardConfig
from afrlift.reward.equation1 import SUCCESS, RewardTerms, record_reward

MeasureFn = Callable[[ElevatorContext, float], object]
"""``measure(context, speed) -> RunRecord``, e.g. the outcome store's ``get_or_run``."""
MasksFn = Callable[[object], Sequence[np.ndarray]]
"""``masks(record) -> list of (H, W) bool masks`` of the record's frames (segmenter or truth)."""


@dataclass(frozen=True)
class StepOutcome:
    """A scored state: belt speed [m/s], mean masses per bucket [kg], outlet share m_o/m_i
    (by total mass), the Eq. (1) terms, and the record's store key."""

    speed: float
    m_i: float
    m_o: float
    outlet_share: float
    terms: RewardTerms
    record_key: str

    @property
    def reward(self) -> float:
        return self.terms.reward

    @property
    def success(self) -> bool:
        return self.terms.branch == SUCCESS

    @property
    def mass_flow(self) -> float:
        """Delivered mass flow into the chute [kg/s] (NaN for a record without its request)."""
        return float("nan") if self.terms.mass_flow is None else self.terms.mass_flow


class StateEvaluator:
    """Turns (context, speed) into a :class:`StepOutcome` through ``measure`` and ``masks``."""

    def __init__(self, measure: MeasureFn, masks: MasksFn,
                 reward_config: RewardConfig = RewardConfig(), cache: bool = True) -> None:
        if not callable(measure) or not callable(masks):
            raise ValueError("measure and masks must be callables: measure(context, speed) -> "
                             "RunRecord, masks(record) -> list of (H, W) masks")
        self.measure = measure
        self.masks = masks
        self.reward_config = reward_config
        self.cache = cache
        self._cache: dict[tuple[str, float], StepOutcome] = {}
        self.distinct: set[tuple[str, float]] = set()
        self.n_measure_calls = 0

    def __call__(self, context: ElevatorContext, speed: float) -> StepOutcome:
        key = (context.key, round(float(speed), 6))
        self.distinct.add(key)
        if self.cache and key in self._cache:
            return self._cache[key]
        record = self.measure(context, float(speed))
        self.n_measure_calls += 1
        terms = record_reward(record, self.masks(record), self.reward_config)
        total_in = float(np.sum(record.inlet_mass))
        out = StepOutcome(speed=float(speed), m_i=record.m_i, m_o=record.m_o,
                          outlet_share=float(np.sum(record.outlet_mass)) / total_in
                          if total_in > 0 else 0.0,
                          terms=terms, record_key=str(getattr(record, "key", "")))
        if self.cache:
            self._cache[key] = out
        return out
