"""Cycles of a greedy policy: the first state an episode revisits.

Greedy evaluation is deterministic: the observation is a function of the state (belt speed,
infeed rate and the fixed context) and the policy takes its most probable action, so the first
time an episode comes back to a state it has been in, it will repeat the same loop of states
until it is truncated. A revisit of a state that is not a success is therefore a failure found
early: a *cycle* (period >= 2, e.g. 0.50 -> 0.75 -> 0.50 m/s) or a *hold* (period 1: the policy
keeps the state, or pushes against a clipped bound). A period-1 revisit of a successful state is
the agent settling on its operating point (the two-action mode, which does not end an episode
at the first success).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Hashable, Sequence


@dataclass(frozen=True)
class Revisit:
    """The first revisit of an episode's state sequence: ``start`` is the index of the state's
    first visit, ``period`` the number of steps between the two visits, ``states`` the loop
    (``states[start:start + period]``)."""

    start: int
    period: int
    states: tuple

    def describe(self, fmt=lambda s: str(s)) -> str:
        """The loop as text, closed on its first state: ``0.5 -> 0.75 -> 0.5``."""
        return " -> ".join(fmt(s) for s in (*self.states, self.states[0]))


def first_revisit(states: Sequence[Hashable]) -> Revisit | None:
    """The first index whose state occurred before, as a :class:`Revisit`; None if every state
    of the sequence is new."""
    seen: dict = {}
    for i, s in enumerate(states):
        if s in seen:
            j = seen[s]
            return Revisit(start=j, period=i - j, states=tuple(states[j:i]))
        seen[s] = i
    return None
