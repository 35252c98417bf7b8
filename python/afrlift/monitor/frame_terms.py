"""Equation (1)'s terms frame by frame, and how far two mask sources' per-frame rewards are apart.

A camera gives masks but no masses, so a frame's terms come from its mask alone: the outlier-free
white pixels in the reward window and in its red region, the share outside the red region, and R
with the mass check left out (m_i = m_o = 0: the penalty or the shaped branch). The exact DBSCAN
outlier removal of :mod:`afrlift.reward` is used unchanged.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Sequence

import numpy as np

from afrlift.reward import RewardConfig, RewardRegions, RewardTerms, frame_reward


def frame_terms(masks: Sequence[np.ndarray], regions: RewardRegions, speed: float,
                config: RewardConfig = RewardConfig()) -> list[RewardTerms]:
    """Eq. (1) of each mask (H, W) on its own, without the mass check."""
    return [frame_reward(m, regions, speed, 0.0, 0.0, config) for m in masks]


@dataclass(frozen=True)
class FrameAgreement:
    """Per-frame agreement of Eq. (1) from two mask sources over ``n`` frames:
    ``same_branch`` (fraction of frames where both took the same branch),
    ``mean_abs_reward_diff`` and ``max_abs_reward_diff`` (|R_a - R_b|), ``mean_abs_share_diff``."""

    n: int
    same_branch: float
    mean_abs_reward_diff: float
    max_abs_reward_diff: float
    mean_abs_share_diff: float

    def to_dict(self) -> dict:
        return asdict(self)


def frame_agreement(masks_a: Sequence[np.ndarray], masks_b: Sequence[np.ndarray], regions: RewardRegions,
                    speed: float = 1.0, config: RewardConfig = RewardConfig()) -> FrameAgreement:
    """Score each frame with both mask sources (:func:`frame_terms`) and summarise."""
    if len(masks_a) != len(masks_b) or not len(masks_a):
        raise ValueError(f"masks_a and masks_b must hold the same number (>= 1) of masks, got "
                         f"{len(masks_a)} and {len(masks_b)}")
    ta, tb = frame_terms(masks_a, regions, speed, config), frame_terms(masks_b, regions, speed, config)
    dr = np.array([abs(a.reward - b.reward) for a, b in zip(ta, tb)])
    ds = np.array([abs(a.share - b.share) for a, b in zip(ta, tb)])
    same = np.array([a.branch == b.branch for a, b in zip(ta, tb)])
    return FrameAgreement(n=len(ta), same_branch=float(same.mean()), mean_abs_reward_diff=float(dr.mean()),
                          max_abs_reward_diff=float(dr.max()), mean_abs_share_diff=float(ds.mean()))
