"""Reward of a state (article Section 2.2.4): DBSCAN outlier removal, reward window from the
scene geometry, Equation (1), and the agreement of two mask sources."""
from afrlift.reward.agreement import RewardAgreement, reward_agreement
from afrlift.reward.config import RewardConfig
from afrlift.reward.equation1 import (PENALTY, SHAPED, SUCCESS, PixelCounts, RewardTerms,
                                      equation1, frame_reward, pixel_counts, record_reward,
                                      state_reward, terms_from_counts)
from afrlift.reward.outliers import DBSCAN, dbscan, mask_noise, remove_outliers
from afrlift.reward.overlay import draw_regions
from afrlift.reward.window import PixelBox, RewardRegions, regions_for_mask, reward_regions

__all__ = [
    "DBSCAN", "PENALTY", "SHAPED", "SUCCESS", "PixelBox", "PixelCounts", "RewardAgreement",
    "RewardConfig", "RewardRegions", "RewardTerms", "dbscan", "draw_regions", "equation1",
    "frame_reward", "mask_noise", "pixel_counts", "record_reward", "regions_for_mask",
    "remove_outliers", "reward_agreement", "reward_regions", "state_reward", "terms_from_counts",
]
