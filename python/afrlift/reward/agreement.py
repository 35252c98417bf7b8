"""How far the reward from one mask source (the segmenter) is from another (ground truth).

The article computes Eq. (1) from segmented frames; here both sources are scored over the same
run records and compared term by term, so the cost of segmentation errors to the controller is a
measured number, not an assumption.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Callable, Iterable, Sequence

import numpy as np

from afrlift.reward.config import RewardConfig
from afrlift.reward.equation1 import RewardTerms, record_reward

MaskSource = Callable[[object], Sequence[np.ndarray]]


@dataclass(frozen=True)
class RewardAgreement:
    """Agreement of Eq. (1) from two mask sources over ``n`` records.

    ``reward_a``/``reward_b``, ``share_a``/``share_b``: per record, shape (n,);
    ``mean_abs_reward_diff``, ``max_abs_reward_diff``; ``mean_abs_share_diff`` (fraction);
    ``branch_agreement``: fraction of records where both chose the same branch of Eq. (1);
    ``share_correlation``: Pearson r of the shares (nan when either is constant).
    """

    n: int
    reward_a: np.ndarray
    reward_b: np.ndarray
    share_a: np.ndarray
    share_b: np.ndarray
    mean_abs_reward_diff: float
    max_abs_reward_diff: float
    mean_abs_share_diff: float
    branch_agreement: float
    share_correlation: float

    def to_dict(self) -> dict:
        d = asdict(self)
        for k, v in d.items():
            if isinstance(v, np.ndarray):
                d[k] = v.tolist()
        return d


def reward_agreement(records: Iterable, masks_a: MaskSource, masks_b: MaskSource,
                     config: RewardConfig = RewardConfig()) -> RewardAgreement:
    """Score every record with both mask sources and summarise their agreement.

    ``masks_a(record)`` and ``masks_b(record)`` return the masks (H, W) of the record's frames.
    """
    ta: list[RewardTerms] = []
    tb: list[RewardTerms] = []
    for rec in records:
        ta.append(record_reward(rec, masks_a(rec), config))
        tb.append(record_reward(rec, masks_b(rec), config))
    if not ta:
        raise ValueError("records must contain at least one run record, got none")
    ra = np.array([t.reward for t in ta])
    rb = np.array([t.reward for t in tb])
    sa = np.array([t.share for t in ta])
    sb = np.array([t.share for t in tb])
    diff = np.abs(ra - rb)
    if len(sa) > 1 and np.std(sa) > 0 and np.std(sb) > 0:
        corr = float(np.corrcoef(sa, sb)[0, 1])
    else:
        corr = float("nan")
    return RewardAgreement(
        n=len(ta), reward_a=ra, reward_b=rb, share_a=sa, share_b=sb,
        mean_abs_reward_diff=float(diff.mean()), max_abs_reward_diff=float(diff.max()),
        mean_abs_share_diff=float(np.mean(np.abs(sa - sb))),
        branch_agreement=float(np.mean([a.branch == b.branch for a, b in zip(ta, tb)])),
        share_correlation=corr)
