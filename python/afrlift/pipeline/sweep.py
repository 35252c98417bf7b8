"""Stage ``sweep`` (Appendix A): m_i, m_o and the window share outside the red region against
belt speed, for one material and PSD, read from the outcome store."""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass

from afrlift.control import ElevatorContext
from afrlift.elevator import StoreMeasure
from afrlift.pipeline.cache import Cache
from afrlift.pipeline.configs import SweepConfig
from afrlift.pipeline.plan import Plan, measure, reward_masks, sweep_context, truth_masks
from afrlift.pipeline.progress import bar
from afrlift.pipeline.results import StageResult
from afrlift.reward import RewardConfig
from afrlift.vision.record_frames import RecordMasks

NAME = "sweep"
log = logging.getLogger("afrlift.pipeline")


@dataclass(frozen=True)
class SweepInputs:
    measure: StoreMeasure
    masks: RecordMasks
    context: ElevatorContext
    progress: bool = False


@dataclass(frozen=True)
class SweepSettings:
    sweep: SweepConfig
    reward: RewardConfig


@dataclass(frozen=True)
class SweepResult(StageResult):
    rows: list
    """One row per speed: speed, m_i, m_o, outlet/fallback/hood shares, window share, reward."""
    material: str
    psd: tuple[float, ...]
    mask_source: str
    best_outlet_share: float
    best_speed: float
    wall_s: float


def run(inputs: SweepInputs, config: SweepSettings, cache: Cache) -> SweepResult:
    from afrlift.reward import record_reward
    t0 = time.perf_counter()
    rows = []
    for v in bar(config.sweep.speeds, inputs.progress, desc="Appendix A sweep", unit="speed"):
        r = inputs.measure(inputs.context, v)
        t = record_reward(r, inputs.masks(r), config.reward)
        rows.append({"speed": float(v), "m_i": r.m_i, "m_o": r.m_o, "outlet_share": r.outlet_share,
                     "fallback_share": r.fallback_share, "hood_share": r.hood_share,
                     "window_share": t.share, "red_fraction": t.red_fraction, "reward": t.reward,
                     "branch": t.branch, "record_wall_s": r.wall_seconds, "key": r.key})
    best = max(rows, key=lambda r: r["outlet_share"])
    out = SweepResult(rows=rows, material=inputs.context.material, psd=tuple(inputs.context.psd),
                      mask_source=inputs.masks.source, best_outlet_share=best["outlet_share"],
                      best_speed=best["speed"], wall_s=time.perf_counter() - t0)
    log.info("sweep: best outlet share %.3f at %.2f m/s", out.best_outlet_share, out.best_speed)
    return out


def _uses_segmenter(plan: Plan) -> bool:
    return "segmenter" in plan.stages and plan.vision.mask_source == "segmenter"


def needs(plan: Plan) -> tuple[str, ...]:
    return ("segmenter",) if _uses_segmenter(plan) else ()


def inputs_for(plan: Plan, done: dict) -> tuple[SweepInputs, SweepSettings]:
    masks = reward_masks(plan, done["segmenter"]) if _uses_segmenter(plan) else truth_masks(plan)
    return (SweepInputs(measure(plan), masks, sweep_context(plan), plan.progress),
            SweepSettings(plan.sweep, plan.reward))
