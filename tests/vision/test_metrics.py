"""Dice, IoU and precision against hand-counted answers."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from afrlift.vision.metrics import (ScoreAccumulator, dice_score, iou_score, precision_score,
                                    segmentation_scores)


def test_scores_match_hand_counts():
    pred = np.zeros((4, 5), bool); pred[0, :4] = True        # 4 predicted
    truth = np.zeros((4, 5), bool); truth[0, 2:] = True; truth[1, 0] = True   # 4 true, 2 overlap
    assert dice_score(pred, truth) == pytest.approx(2 * 2 / (4 + 4))
    assert iou_score(pred, truth) == pytest.approx(2 / 6)
    assert precision_score(pred, truth) == pytest.approx(2 / 4)


def test_empty_masks_conventions():
    z = np.zeros((3, 3), bool)
    one = z.copy(); one[1, 1] = True
    assert dice_score(z, z) == 1.0 and iou_score(z, z) == 1.0 and precision_score(z, z) == 1.0
    assert dice_score(z, one) == 0.0 and precision_score(z, one) == 0.0
    assert precision_score(one, z) == 0.0


def test_accumulator_pools_pixels_and_keeps_per_image_means():
    a_pred = np.ones((1, 2, 2), bool); a_true = np.ones((1, 2, 2), bool)   # dice 1
    b_pred = np.zeros((1, 2, 2), bool); b_pred[0, 0, 0] = True
    b_true = np.zeros((1, 2, 2), bool); b_true[0, 1, 1] = True              # dice 0
    acc = ScoreAccumulator()
    acc.update(torch.from_numpy(a_pred[:, None]), a_true)
    acc.update(b_pred, torch.from_numpy(b_true))
    s = acc.result()
    assert s.n_images == 2 and s.mean_dice == pytest.approx(0.5)
    assert s.dice == pytest.approx(2 * 4 / (5 + 5)) and (s.tp, s.fp, s.fn) == (4, 1, 1)
    assert segmentation_scores(np.concatenate([a_pred, b_pred]), np.concatenate([a_true, b_true])) == s
    with pytest.raises(ValueError, match="same shape"):
        dice_score(np.zeros((2, 2)), np.zeros((3, 2)))
