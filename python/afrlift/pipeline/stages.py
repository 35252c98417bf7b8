"""The stage list, defined once: the order in which a run calls the stages.

Each stage module has ``NAME`` (its name in the config's ``stages``), ``run(inputs, config,
cache) -> <Stage>Result``, ``inputs_for(plan, done) -> (inputs, config)`` (what it reads from
the plan and the results ``done`` so far) and ``needs(plan)`` (the stages whose results it
reads, run first even when the config does not list them); a stage with ``enabled(plan)``
runs only where that is true (``dqn`` with ``evaluation.dqn_steps`` > 0, ``monitor`` with a
camera input), and where it is not, the log says why (its ``SKIPPED``). ``report`` comes last.
"""
from __future__ import annotations

import logging

from afrlift.pipeline import agent, dataset, dqn, evaluation, fill, monitor, segmenter, sweep

STAGES = (fill, dataset, segmenter, monitor, agent, dqn, evaluation, sweep)
REPORT = "report"
MONITOR = monitor.NAME
"""A camera's frames through the segmenter and Eq. (1) (:mod:`afrlift.pipeline.monitor`): right
after the segmenter, or alone (``stages=[monitor]``, +experiment=monitor)."""
NAMES = tuple(s.NAME for s in STAGES if s is not monitor) + (REPORT, MONITOR)
"""Every name ``stages`` in the config may hold: the stages, the report, the monitor."""
log = logging.getLogger("afrlift.pipeline")


def to_run(plan) -> list:
    """The stage modules a run of ``plan`` calls, in order: those it lists and what they need."""
    wanted = set(plan.stages)
    for stage in reversed(STAGES):          # a stage only needs stages before it
        if stage.NAME in wanted:
            wanted.update(stage.needs(plan))
    chosen = []
    for s in STAGES:
        if s.NAME not in wanted:
            continue
        if getattr(s, "enabled", lambda p: True)(plan):
            chosen.append(s)
        else:
            log.info("stage %s skipped: %s", s.NAME, getattr(s, "SKIPPED", "not enabled by the config"))
    return chosen
