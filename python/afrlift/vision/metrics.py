"""Segmentation metrics of Table 3: dice, IoU and segmentation precision (plus recall).

Scores are pooled over all pixels of a set (true/false positives summed over images, then the
ratio), and the per-image mean is kept beside. Conventions for empty masks: when prediction and
truth are both empty, dice = IoU = precision = recall = 1; precision with no predicted pixel is
1 if nothing was missed, else 0.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class SegmentationScores:
    """Pooled scores over a set, per-image means (``mean_*``) and the pixel counts."""

    dice: float
    iou: float
    precision: float
    recall: float
    mean_dice: float
    mean_iou: float
    n_images: int
    tp: int
    fp: int
    fn: int

    def to_dict(self) -> dict:
        return asdict(self)


def _ratios(tp: float, fp: float, fn: float) -> tuple[float, float, float, float]:
    if tp + fp + fn == 0:
        return 1.0, 1.0, 1.0, 1.0
    dice = 2 * tp / (2 * tp + fp + fn)
    iou = tp / (tp + fp + fn)
    precision = tp / (tp + fp) if tp + fp else (1.0 if fn == 0 else 0.0)
    recall = tp / (tp + fn) if tp + fn else 1.0
    return float(dice), float(iou), float(precision), float(recall)


def dice_score(pred: np.ndarray, target: np.ndarray) -> float:
    """Dice 2|A∩B| / (|A| + |B|) of two boolean masks of the same shape (pooled over all axes)."""
    tp, fp, fn = _counts(pred, target)
    return _ratios(tp, fp, fn)[0]


def iou_score(pred: np.ndarray, target: np.ndarray) -> float:
    """IoU |A∩B| / |A∪B| of two boolean masks."""
    tp, fp, fn = _counts(pred, target)
    return _ratios(tp, fp, fn)[1]


def precision_score(pred: np.ndarray, target: np.ndarray) -> float:
    """Segmentation precision |A∩B| / |A| (A: prediction)."""
    tp, fp, fn = _counts(pred, target)
    return _ratios(tp, fp, fn)[2]


def _counts(pred, target) -> tuple[int, int, int]:
    pred = np.asarray(pred, dtype=bool)
    target = np.asarray(target, dtype=bool)
    if pred.shape != target.shape:
        raise ValueError(f"pred and target must have the same shape, got {pred.shape} and {target.shape}")
    tp = int(np.count_nonzero(pred & target))
    return tp, int(np.count_nonzero(pred)) - tp, int(np.count_nonzero(target)) - tp


class ScoreAccumulator:
    """Sums counts over batches of (N, H, W) or (N, 1, H, W) boolean masks (numpy or torch)."""

    def __init__(self) -> None:
        self.tp = self.fp = self.fn = 0
        self._dice: list[float] = []
        self._iou: list[float] = []

    def update(self, pred, target) -> None:
        pred = _as_numpy_bool(pred)
        target = _as_numpy_bool(target)
        if pred.shape != target.shape:
            raise ValueError(f"pred and target must have the same shape, got {pred.shape} and {target.shape}")
        for p, t in zip(pred, target):
            tp, fp, fn = _counts(p, t)
            self.tp += tp; self.fp += fp; self.fn += fn
            d, i, _, _ = _ratios(tp, fp, fn)
            self._dice.append(d); self._iou.append(i)

    def result(self) -> SegmentationScores:
        dice, iou, precision, recall = _ratios(self.tp, self.fp, self.fn)
        n = len(self._dice)
        return SegmentationScores(dice=dice, iou=iou, precision=precision, recall=recall,
                                  mean_dice=float(np.mean(self._dice)) if n else 1.0,
                                  mean_iou=float(np.mean(self._iou)) if n else 1.0,
                                  n_images=n, tp=self.tp, fp=self.fp, fn=self.fn)


def _as_numpy_bool(x) -> np.ndarray:
    if hasattr(x, "detach"):
        x = x.detach().cpu().numpy()
    x = np.asarray(x).astype(bool)
    if x.ndim == 4 and x.shape[1] == 1:
        x = x[:, 0]
    if x.ndim == 2:
        x = x[None]
    return x


def segmentation_scores(pred: np.ndarray, target: np.ndarray) -> SegmentationScores:
    """Scores of predicted masks against the truth, both bool (N, H, W) (or (H, W))."""
    acc = ScoreAccumulator()
    acc.update(pred, target)
    return acc.result()
