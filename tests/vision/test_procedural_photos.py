"""Procedural particle photos: deterministic, material-specific, on a backdrop Algorithm 1 removes."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from afrlift.vision.procedural_photos import procedural_photos
from afrlift.vision.sprites import SeparationParams


def test_photos_are_deterministic_and_a_prefix_of_a_larger_bank():
    a = procedural_photos("wood", 3, seed=11, size=96)
    b = procedural_photos("wood", 5, seed=11, size=96)
    for x, y in zip(a, b):
        assert np.array_equal(x.image, y.image) and np.array_equal(x.mask, y.mask)
    c = procedural_photos("wood", 3, seed=12, size=96)
    assert not np.array_equal(a[0].image, c[0].image)


def test_photos_differ_between_photos_and_materials():
    wood = procedural_photos("wood", 6, seed=0, size=96)
    paper = procedural_photos("paper", 6, seed=0, size=96)
    assert len({w.mask.sum() for w in wood}) == 6  # irregular outlines, not one template
    sat = lambda ps: np.mean([cv2.cvtColor(p.image, cv2.COLOR_RGB2HSV)[p.mask][:, 1].mean() for p in ps])  # noqa: E731
    assert sat(paper) < sat(wood)  # paper is mostly unsaturated, wood brown


def test_backdrop_is_inside_the_default_background_range():
    p = SeparationParams()
    for photo in procedural_photos("paper", 4, seed=1, size=96):
        hsv = cv2.cvtColor(photo.image, cv2.COLOR_RGB2HSV)
        bg = cv2.inRange(hsv, np.array(p.background_hsv_low, np.uint8),
                         np.array(p.background_hsv_high, np.uint8)) > 0
        far = ~cv2.dilate(photo.mask.astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)
        assert bg[far].mean() > 0.99
        inner = cv2.erode(photo.mask.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
        assert bg[inner].mean() < 0.01


def test_bad_arguments_raise_value_error_naming_them():
    with pytest.raises(ValueError, match=r"material.*'glass'"):
        procedural_photos("glass", 1, seed=0)
    with pytest.raises(ValueError, match=r"^n must"):
        procedural_photos("wood", 0, seed=0)
