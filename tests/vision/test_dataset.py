"""Datasets on disk: deterministic build and split, hashes, corrupt/missing files named,
the torch Dataset's Table 1 preprocessing."""
from __future__ import annotations

import json

import cv2
import numpy as np
import pytest
import torch

from ballistic_frames import random_ballistic_frames
from afrlift.vision.dataset import (DatasetError, SegmentationDataset, build_dataset, load_arrays,
                                    load_manifest, split_ids)
from afrlift.vision.frame_style import StyleRanges
from afrlift.vision.preprocess import network_input, preprocess, to_network_layout, to_target


@pytest.fixture(scope="module")
def frames():
    return random_ballistic_frames(10, seed=1, frames_per_run=5)


@pytest.fixture()
def built(tmp_path, frames, small_bank):
    return build_dataset(frames, tmp_path / "ds", bank=small_bank, width=64, height=40, seed=3)


def test_split_is_80_20_deterministic_in_the_seed():
    a, b, c = split_ids(100, 0.2, 1), split_ids(100, 0.2, 1), split_ids(100, 0.2, 2)
    assert (a == "test").sum() == 20 and (a == b).all() and not (a == c).all()


def test_build_writes_pngs_and_a_manifest_that_verifies(built):
    m = load_manifest(built.root)
    assert len(m.items("train")) == 8 and len(m.items("test")) == 2
    imgs, masks = load_arrays(m, "train")
    assert imgs.shape == (8, 40, 64, 3) and imgs.dtype == np.uint8
    assert masks.shape == (8, 40, 64) and masks.dtype == bool and masks.any()
    assert not list(built.root.rglob(".*.tmp"))  # atomic writes left no temporaries
    item = m.items()[0]
    assert set(item) >= {"image_sha256", "mask_sha256", "split", "material", "coverage"}


def test_same_seed_gives_the_same_files(tmp_path, frames, small_bank, built):
    again = build_dataset(frames, tmp_path / "again", bank=small_bank, width=64, height=40, seed=3)
    h1 = [(i["image_sha256"], i["mask_sha256"], i["split"]) for i in built.items()]
    h2 = [(i["image_sha256"], i["mask_sha256"], i["split"]) for i in again.items()]
    assert h1 == h2
    with pytest.raises(FileExistsError):
        build_dataset(frames, tmp_path / "again", bank=small_bank, width=64, height=40, seed=3)


def test_corrupt_and_missing_files_are_reported_by_name(built):
    items = built.items()
    (built.root / items[1]["image"]).write_bytes(b"not a png")
    (built.root / items[4]["mask"]).unlink()
    with pytest.raises(DatasetError) as exc:
        load_manifest(built.root)
    msg = str(exc.value)
    assert f"{items[1]['image']} (corrupt" in msg and f"{items[4]['mask']} (missing)" in msg
    load_manifest(built.root, verify=False)  # reading without verification still works


def test_manifest_of_another_version_is_refused(built):
    path = built.root / "manifest.json"
    data = json.loads(path.read_text())
    data["version"] = 99
    path.write_text(json.dumps(data))
    with pytest.raises(DatasetError, match="version 99"):
        load_manifest(built.root)


def test_torch_dataset_keeps_uint8_in_memory_and_the_network_sees_the_preprocessed_values(built):
    ds = SegmentationDataset(built.root, "train", median_ksize=3)
    assert ds.images.dtype == torch.uint8 and ds.masks.dtype == torch.uint8
    img, mask = load_arrays(built, "train")
    x = to_network_layout(ds.images[:3])                     # a training batch, as the loop makes it
    assert x.dtype == torch.float32 and np.array_equal(x.numpy(), preprocess(img[:3], 3))
    assert np.array_equal(to_target(ds.masks[:3]).numpy(), mask[:3, None].astype(np.float32))


def test_torch_dataset_applies_median_filter_and_scales_to_unit_range(built):
    ds = SegmentationDataset(built.root, "test", median_ksize=3)
    x, y = ds[0]
    assert tuple(x.shape) == (3, 40, 64) and tuple(y.shape) == (1, 40, 64)
    assert 0.0 <= float(x.min()) and float(x.max()) <= 1.0
    img, mask = load_arrays(built, "test")
    expected = cv2.medianBlur(img[0], 3).transpose(2, 0, 1).astype(np.float32) / 255.0
    assert np.allclose(x.numpy(), expected)
    assert np.array_equal(y.numpy()[0] > 0.5, mask[0])
    assert np.allclose(preprocess(img[0], 0), img[0].transpose(2, 0, 1) / 255.0)
    with pytest.raises(ValueError, match=r"split must be one of \('train', 'test'\), got 'val'"):
        SegmentationDataset(built.root, "val")
    with pytest.raises(ValueError, match=r"median_ksize must be one of .*, got 4"):
        preprocess(img, 4)


@pytest.mark.parametrize("median_ksize", [0, 3])
def test_inference_input_equals_the_training_preprocessing_bit_for_bit(built, median_ksize):
    img, _ = load_arrays(built, "test")
    import torch
    fast = network_input(img, median_ksize)
    ref = to_network_layout(torch.from_numpy(preprocess(img, median_ksize)))
    assert fast.shape == ref.shape and fast.dtype == torch.float32
    assert fast.is_contiguous(memory_format=torch.channels_last)
    assert torch.equal(fast, ref)
    with pytest.raises(ValueError, match=r"images must be uint8 \(H, W, 3\) or \(N, H, W, 3\), got float64"):
        network_input(img.astype(np.float64), median_ksize)


def test_shifted_set_uses_other_backgrounds(tmp_path, frames, small_bank):
    m = build_dataset(frames[:3], tmp_path / "shifted", bank=small_bank, width=64, height=40, seed=9,
                      style=StyleRanges.shifted(), test_fraction=1.0)
    assert all(i["split"] == "test" for i in m.items())
    assert {i["style"]["background"] for i in m.items()} <= set(StyleRanges.shifted().backgrounds)
