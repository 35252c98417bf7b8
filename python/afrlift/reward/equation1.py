"""Equation (1) of the article: the reward of one state from its masks and its masses.

Per frame: remove DBSCAN noise pixels from the mask (:mod:`afrlift.reward.outliers`), count the
white pixels inside the reward window and inside its red region (:mod:`afrlift.reward.window`).
Per state (one run record, several frames): the counts are pooled over its frames, so every
white pixel weighs the same, and Eq. (1) is applied once::

    share = (white - red) / white          (fraction outside the red region; 0 if white == 0)
    R = success_reward + throughput_weight * q   if m_i > 0 and m_o >= success_ratio * m_i
      = penalty_offset + share              elif 1 - share > red_threshold
      = base_offset + share_weight * share + speed_weight * (1 - norm(v))   otherwise

An empty window (no white pixel after outlier removal) gives share 0 and red fraction 0: nothing
is seen falling back, nothing is seen reaching the chute, so the shaped branch applies with no
share term. ``RewardTerms.empty`` flags it.

``q`` is the delivered mass flow into the chute over the feed mass flow at
``throughput_reference`` (:mod:`afrlift.elevator.throughput`); with ``throughput_weight`` 0 (the
default) the success branch is the article's +2.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Sequence

import numpy as np

from afrlift.elevator.frames import WindowGeometry
from afrlift.elevator.throughput import delivered_mass_flow, feed_mass_flow
from afrlift.reward.config import RewardConfig
from afrlift.reward.outliers import _as_mask, remove_outliers
from afrlift.reward.window import RewardRegions, reduce_mask, reduce_regions, regions_for_mask
from afrlift.validation import is_real, require

SUCCESS, PENALTY, SHAPED = "success", "penalty", "shaped"


@dataclass(frozen=True)
class PixelCounts:
    """White pixels of one mask after outlier removal: in the window, in its red region,
    and how many were removed as outliers (whole image)."""

    window: int
    red: int
    outliers: int

    def __add__(self, other: "PixelCounts") -> "PixelCounts":
        return PixelCounts(self.window + other.window, self.red + other.red,
                           self.outliers + other.outliers)


@dataclass(frozen=True)
class RewardTerms:
    """Everything Eq. (1) used for one frame or one state, and the reward it gave.

    ``share``: fraction of window pixels outside the red region [0..1]; ``red_fraction`` =
    1 - share (0 for an empty window); ``speed`` [m/s] and ``speed_norm`` [0..1]; ``m_i``,
    ``m_o``: mean inlet and outlet mass per bucket [kg]; ``branch``: "success", "penalty" or
    "shaped"; ``reward``: R; ``n_frames``: masks pooled.
    """

    window_px: int
    red_px: int
    outlier_px: int
    share: float
    red_fraction: float
    empty: bool
    speed: float
    speed_norm: float
    m_i: float
    m_o: float
    branch: str
    reward: float
    n_frames: int = 1
    mass_flow: float | None = None
    """Delivered mass flow into the chute [kg/s] (None where the record carries no request)."""
    throughput: float = 0.0
    """q: ``mass_flow`` over the feed mass flow at ``RewardConfig.throughput_reference``."""

    def to_dict(self) -> dict:
        return asdict(self)


def _as_float_in(name: str, value, lo: float, hi: float = math.inf) -> float:
    """``value`` as a float, which must be finite and in [lo, hi]."""
    v = float(value)
    require(is_real(v, lo, hi), "equation1", name, value,
            f"a finite number >= {lo}" if hi == math.inf else f"a finite number in [{lo}, {hi}]")
    return v


def equation1(share: float, red_fraction: float, speed: float, m_i: float, m_o: float,
              config: RewardConfig = RewardConfig(), throughput: float = 0.0) -> tuple[float, str]:
    """Eq. (1) from its inputs: returns (reward, branch).

    ``share`` and ``red_fraction`` in [0, 1]; ``speed`` [m/s] > 0; ``m_i``, ``m_o`` [kg] >= 0;
    ``throughput`` q >= 0 (used only with ``config.throughput_weight`` > 0).
    """
    share = _as_float_in("share", share, 0.0, 1.0)
    red_fraction = _as_float_in("red_fraction", red_fraction, 0.0, 1.0)
    speed = _as_float_in("speed", speed, 0.0)
    m_i = _as_float_in("m_i", m_i, 0.0)
    m_o = _as_float_in("m_o", m_o, 0.0)
    if m_i > 0.0 and m_o >= config.success_ratio * m_i:
        if config.throughput_weight > 0.0:
            q = _as_float_in("throughput", throughput, 0.0)
            return float(config.success_reward + config.throughput_weight * q), SUCCESS
        return float(config.success_reward), SUCCESS
    if red_fraction > config.red_threshold:
        return float(config.penalty_offset + share), PENALTY
    return float(config.base_offset + config.share_weight * share
                 + config.speed_weight * (1.0 - config.normalised_speed(speed))), SHAPED


def pixel_counts(mask, regions: RewardRegions, config: RewardConfig = RewardConfig()) -> PixelCounts:
    """Outlier-free white pixels of ``mask`` (H, W) in the reward window and its red region,
    counted on the mask reduced by ``config.mask_pool``."""
    m = _as_mask(mask)
    if m.shape != (regions.height, regions.width):
        raise ValueError(f"mask shape {m.shape} does not match the regions' image "
                         f"({regions.height}, {regions.width})")
    if config.mask_pool > 1:
        m, regions = reduce_mask(m, config.mask_pool), reduce_regions(regions, config.mask_pool)
    total = int(np.count_nonzero(m))
    if config.remove_outliers and total:
        m = remove_outliers(m, config.eps_for(regions.width, regions.height), config.min_samples)
    kept = int(np.count_nonzero(m))
    return PixelCounts(window=int(np.count_nonzero(m[regions.window.slices])),
                       red=int(np.count_nonzero(m[regions.red.slices])),
                       outliers=total - kept)


def terms_from_counts(counts: PixelCounts, speed: float, m_i: float, m_o: float,
                      config: RewardConfig = RewardConfig(), n_frames: int = 1,
                      mass_flow: float | None = None, throughput: float = 0.0) -> RewardTerms:
    """Eq. (1) from pooled pixel counts (``mass_flow`` [kg/s] and q = ``throughput`` for the
    success branch's throughput term)."""
    empty = counts.window == 0
    share = 0.0 if empty else (counts.window - counts.red) / counts.window
    red_fraction = 0.0 if empty else counts.red / counts.window
    reward, branch = equation1(share, red_fraction, speed, m_i, m_o, config, throughput)
    return RewardTerms(window_px=counts.window, red_px=counts.red, outlier_px=counts.outliers,
                       share=share, red_fraction=red_fraction, empty=empty, speed=float(speed),
                       speed_norm=config.normalised_speed(speed), m_i=float(m_i), m_o=float(m_o),
                       branch=branch, reward=reward, n_frames=n_frames,
                       mass_flow=None if mass_flow is None else float(mass_flow),
                       throughput=float(throughput))


def frame_reward(mask, regions: RewardRegions, speed: float, m_i: float, m_o: float,
                 config: RewardConfig = RewardConfig()) -> RewardTerms:
    """Eq. (1) of a single mask (H, W) with the regions of its camera."""
    return terms_from_counts(pixel_counts(mask, regions, config), speed, m_i, m_o, config)


def state_reward(masks: Sequence[np.ndarray], geometry: WindowGeometry, speed: float,
                 m_i: float, m_o: float, config: RewardConfig = RewardConfig(),
                 mass_flow: float | None = None, throughput: float = 0.0) -> RewardTerms:
    """Eq. (1) of one state: counts pooled over its masks (all of one shape (H, W)).

    ``geometry`` is the record's window; the camera is the one whose image has the masks' shape.
    No masks gives an empty window.
    """
    masks = list(masks)
    counts = PixelCounts(0, 0, 0)
    if masks:
        shape = np.shape(masks[0])
        regions = regions_for_mask(geometry, shape)
        for k, mask in enumerate(masks):
            if np.shape(mask) != shape:
                raise ValueError(f"masks[{k}] has shape {np.shape(mask)}, expected {shape} "
                                 f"like masks[0]")
            counts = counts + pixel_counts(mask, regions, config)
    return terms_from_counts(counts, speed, m_i, m_o, config, n_frames=len(masks),
                             mass_flow=mass_flow, throughput=throughput)


def record_throughput(record, config: RewardConfig = RewardConfig()) -> tuple[float | None, float]:
    """(delivered mass flow [kg/s], q) of a record. A record without its measurement request
    (a hand-built one) gives (None, 0) when the throughput term is off, else an error."""
    try:
        flow = delivered_mass_flow(record)
        ref = feed_mass_flow(record, config.throughput_reference)
    except (ValueError, KeyError, TypeError):  # no (or an older) request: only the term needs it
        if config.throughput_weight > 0.0:
            raise
        return None, 0.0
    return flow, flow / ref


def record_reward(record, masks: Sequence[np.ndarray],
                  config: RewardConfig = RewardConfig()) -> RewardTerms:
    """Eq. (1) of a RunRecord from the masks of its frames (segmenter or ground truth)."""
    flow, q = record_throughput(record, config)
    return state_reward(masks, record.window, record.speed, record.m_i, record.m_o, config,
                        mass_flow=flow, throughput=q)
