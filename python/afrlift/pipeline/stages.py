"""The stage list, defined once: the order in which a run calls the stages.

Each stage module has ``NAME`` (its name in the config's ``stages``), ``run(inputs, config,
cache) -> <Stage>Result``, ``inputs_for(plan, done) -> (inputs, config)`` (what it reads from
the plan and the results ``done`` so far) and ``needs(plan)`` (the stages whose results it
reads, run first even when the config does not list them); a stage with ``enabled(plan)``
runs only where that is true (``dqn`` with ``evaluation.dqn_steps`` > 0). ``report`` comes last.
"""
from __future__ import annotations

from afrlift.pipeline import agent, dataset, dqn, evaluation, fill, segmenter, sweep

STAGES = (fill, dataset, segmenter, agent, dqn, evaluation, sweep)
REPORT = "report"
MONITOR = "monitor"
"""A camera's video through the segmenter and Eq. (1) (:mod:`afrlift.monitor`): run alone."""
NAMES = tuple(s.NAME for s in STAGES) + (REPORT, MONITOR)
"""Every name ``stages`` in the config may hold, in run order."""


def to_run(plan) -> list:
    """The stage modules a run of ``plan`` calls, in order: those it lists and what they need."""
    wanted = set(plan.stages)
    for stage in reversed(STAGES):          # a stage only needs stages before it
        if stage.NAME in wanted:
            wanted.update(stage.needs(plan))
    return [s for s in STAGES if s.NAME in wanted and getattr(s, "enabled", lambda p: True)(plan)]
