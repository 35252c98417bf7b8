"""End to end at a tiny scale: stand-in frames -> dataset -> UNet training -> Segmenter masks."""
from __future__ import annotations

import numpy as np
import pytest

from afrlift.vision import Segmenter, StyleRanges
from ballistic_frames import random_ballistic_frames
from afrlift.vision.dataset import SegmentationDataset, build_dataset, load_arrays
from afrlift.vision.metrics import segmentation_scores
from afrlift.vision.train import train
from afrlift.vision.train_config import TrainConfig


@pytest.mark.slow
def test_small_unet_learns_to_segment_synthetic_discharge_frames(tmp_path, small_bank):
    frames = random_ballistic_frames(60, seed=0)
    # the plain style: this checks that the training loop learns, not the randomisation
    m = build_dataset(frames, tmp_path / "ds", bank=small_bank, width=64, height=48, seed=0,
                      style=StyleRanges.plain())
    cfg = TrainConfig(model_kwargs={"width": 8, "depth": 3}, epochs=8, batch_size=8, lr=3e-3,
                      amp="off", num_threads=2, progress=False, lr_schedule="cosine", time_limit_s=0.0,
                      median_ksize=3)
    res = train(cfg, SegmentationDataset(m, "train"), SegmentationDataset(m, "test"), tmp_path / "run")
    assert res.best_dice > 0.6
    seg = Segmenter.from_checkpoint(res.best_checkpoint)
    imgs, masks = load_arrays(m, "test")
    s = segmentation_scores(seg.predict(imgs), masks)
    # the Segmenter runs a copy with batch norm folded in: equal to float32 rounding, which may
    # flip a pixel whose probability is within ~1e-6 of the threshold
    assert s.dice == pytest.approx(res.best_dice, abs=2e-3)
    assert np.isfinite(s.iou) and s.precision > 0.5
