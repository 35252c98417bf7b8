"""Segmenter: checkpoint in, uint8 frames in, boolean masks out, batched, any frame size."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from afrlift.vision import Segmenter, models
from afrlift.vision.checkpoint import save_checkpoint
from afrlift.vision.preprocess import preprocess


@pytest.fixture()
def checkpoint(tmp_path):
    torch.manual_seed(0)
    m = models.UNet(width=4, depth=2)
    with torch.no_grad():  # make the net's output depend on the input in a known way
        for p in m.parameters():
            p.add_(torch.randn_like(p) * 0.1)
    m.eval()
    with torch.no_grad():  # centre the logits so that about half the pixels are "material"
        logits = m(torch.from_numpy(preprocess(frames(5), 3)))
        m.head.bias -= logits.median()
    path = tmp_path / "best.pt"
    save_checkpoint(path, {"model_name": "unet", "model_config": m.config, "model_state": m.state_dict(),
                           "preprocess": {"median_ksize": 3}, "threshold": 0.5})
    return path, m


def frames(n, h=32, w=48, seed=0):
    return np.random.default_rng(seed).integers(0, 256, (n, h, w, 3), dtype=np.uint8)


def test_segmenter_reproduces_the_network_with_its_preprocessing(checkpoint):
    path, m = checkpoint
    seg = Segmenter.from_checkpoint(path, batch_size=3)
    f = frames(5)
    with torch.no_grad():
        expect = torch.sigmoid(m(torch.from_numpy(preprocess(f, 3))))[:, 0].numpy() > 0.5
    masks = seg.predict(f)
    assert masks.dtype == bool and masks.shape == (5, 32, 48)
    assert np.array_equal(masks, expect)
    assert 0 < masks.mean() < 1
    # batched, one by one, as a list: the same
    assert np.array_equal(np.stack([seg.predict(x) for x in f]), masks)
    assert np.array_equal(seg(list(f)), masks)


def test_frames_of_a_size_off_the_stride_are_padded_and_cropped_back(checkpoint):
    seg = Segmenter.from_checkpoint(checkpoint[0])
    out = seg.predict(frames(2, 30, 45))
    assert out.shape == (2, 30, 45)


def test_bad_frames_are_rejected():
    seg = Segmenter(models.UNet(width=2, depth=1))
    with pytest.raises(ValueError, match=r"frames must be uint8 RGB"):
        seg.predict(np.zeros((2, 8, 8, 3), np.float32))
    with pytest.raises(ValueError, match="one shape"):
        seg.predict([np.zeros((8, 8, 3), np.uint8), np.zeros((8, 10, 3), np.uint8)])
    with pytest.raises(ValueError, match=r"threshold must be a number in \(0.0, 1.0\), got 1.5"):
        Segmenter(models.UNet(width=2, depth=1), threshold=1.5)
