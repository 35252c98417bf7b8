"""Stage ``monitor``: a camera's frames through the segmenter and Eq. (1) (:mod:`afrlift.monitor`),
right after the segmenter, where the run is given a camera input (``monitor.input``).

The article's Fig. 19 applies the network to real photographs; this stage does it to a camera's
video, a folder of images or a stream: each frame is rectified through the homography of the
window's corners, segmented and scored. The checkpoint is ``monitor.checkpoint`` where given,
else the run's own segmenter (the segmenter stage's ``best.pt``, linked as
``<run>/segmenter/best.pt``). It writes into ``<run>/monitor/`` (masks, overlay video,
``terms.csv``, ``reward.png``, ``fig19_monitor.png``, ``report.html``); the main report shows
its Fig. 19 panel beside the shifted set's. Not cached: the camera is read on every run (a
stream has no content to key on). Without a camera input the stage is skipped.
"""
from __future__ import annotations

import dataclasses
import logging
from dataclasses import dataclass
from typing import TYPE_CHECKING

from afrlift.pipeline.cache import Cache
from afrlift.pipeline.configs import MonitorStageConfig

if TYPE_CHECKING:
    from afrlift.monitor.run import MonitorResult
    from afrlift.pipeline.plan import Plan
    from afrlift.pipeline.segmenter import SegmenterResult

NAME = "monitor"
SKIPPED = ("no camera input (monitor.input, with monitor.window_corners, runs the segmenter "
           "on a camera's frames)")
"""Why the stage does not run where :func:`enabled` is false (the run's log says it)."""
log = logging.getLogger("afrlift.pipeline")


@dataclass(frozen=True)
class MonitorInputs:
    segmenter: SegmenterResult | None = None
    """The run's segmenter: its checkpoint where ``monitor.checkpoint`` is not given."""


def checkpoint_of(inputs: MonitorInputs, config: MonitorStageConfig) -> str:
    """The checkpoint the camera's frames go through."""
    if not config.own_segmenter:
        return config.monitor.checkpoint
    if inputs.segmenter is None:
        raise ValueError("monitor.checkpoint is not given and the run trained no segmenter: give "
                         "monitor.checkpoint or run the segmenter stage before the monitor")
    return inputs.segmenter.checkpoint


def run(inputs: MonitorInputs, config: MonitorStageConfig, cache: Cache) -> MonitorResult:
    from afrlift.monitor import run_monitor
    cfg = dataclasses.replace(config.monitor, checkpoint=checkpoint_of(inputs, config))
    res = run_monitor(cfg, config.out_dir)
    log.info("monitor: %d frames of %s, mean R %.3f, branches %s, segmenter %.1f CPU ms/frame, "
             "report %s", res.n_frames, cfg.input, res.mean_reward, res.branches,
             res.segmenter_ms_per_frame, res.report)
    return res


def enabled(plan: Plan) -> bool:
    return plan.monitor is not None


def needs(plan: Plan) -> tuple[str, ...]:
    return ("segmenter",) if plan.monitor is not None and plan.monitor.own_segmenter else ()


def inputs_for(plan: Plan, done: dict) -> tuple[MonitorInputs, MonitorStageConfig]:
    return MonitorInputs(done.get("segmenter")), plan.monitor
