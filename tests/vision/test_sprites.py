"""Algorithm 1 (background separation) against photos whose particle mask is known."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from afrlift.vision.metrics import iou_score
from afrlift.vision.procedural_photos import procedural_photos
from afrlift.vision.sprites import (PhotoError, SeparationParams, estimate_background_range,
                                    read_photo, separate_background, sprites_from_folder)


def known_shape_photo(size: int = 160) -> tuple[np.ndarray, np.ndarray]:
    """A brown, grainy, star-like polygon on a noisy blue backdrop, and its exact mask."""
    rng = np.random.default_rng(5)
    img = np.empty((size, size, 3), np.float32)
    img[:] = (30, 70, 160)
    img += rng.normal(0, 3, img.shape)
    ang = np.linspace(0, 2 * np.pi, 11, endpoint=False)
    r = np.where(np.arange(11) % 2, 35, 60)
    pts = np.stack([size / 2 + r * np.cos(ang), size / 2 + r * np.sin(ang)], 1).astype(np.int32)
    mask = np.zeros((size, size), np.uint8)
    cv2.fillPoly(mask, [pts], 1)
    grain = 1 + 0.15 * np.sin(np.arange(size) / 2.0)[None, :, None]
    wood = np.array([170, 120, 70], np.float32) * grain
    img = np.where(mask[..., None] > 0, wood + rng.normal(0, 3, img.shape), img)
    return np.clip(img, 0, 255).astype(np.uint8), mask.astype(bool)


def test_algorithm1_recovers_known_shape_with_iou_above_0_95():
    photo, truth = known_shape_photo()
    sprite = separate_background(photo)
    assert iou_score(sprite.mask_in(truth.shape), truth) > 0.95


def test_algorithm1_alpha_is_opaque_inside_and_transparent_on_the_background():
    photo, truth = known_shape_photo()
    s = separate_background(photo)
    alpha = np.zeros(truth.shape, np.uint8)
    r, c = s.origin
    alpha[r:r + s.rgba.shape[0], c:c + s.rgba.shape[1]] = s.rgba[..., 3]
    inner = cv2.erode(truth.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    outer = ~cv2.dilate(truth.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    assert (alpha[inner] == 255).all()
    assert (alpha[outer] == 0).all()
    # the sprite keeps the particle's colours (bitwise and of the photo), not the background's
    assert np.abs(s.rgba[s.mask][:, :3].mean(0) - photo[truth].mean(0)).max() < 6


@pytest.mark.parametrize("material", ["wood", "paper"])
def test_algorithm1_recovers_procedural_photo_masks(material):
    for p in procedural_photos(material, 8, seed=3, size=128):
        s = separate_background(p.image)
        assert iou_score(s.mask_in(p.mask.shape), p.mask) > 0.93, material


def test_photo_without_particle_raises_photo_error():
    blue = np.zeros((64, 64, 3), np.uint8)
    blue[:] = (30, 70, 160)
    with pytest.raises(PhotoError, match="no particle"):
        separate_background(blue)


def test_separation_params_reject_bad_values_naming_them():
    with pytest.raises(ValueError, match=r"blur_ksize.*odd"):
        SeparationParams(blur_ksize=4)
    with pytest.raises(ValueError, match=r"background_hsv_high\[0\].*\[0, 179\].*200"):
        SeparationParams(background_hsv_high=(200, 255, 255))
    with pytest.raises(ValueError, match="threshold"):
        SeparationParams(threshold=300)


def test_background_range_estimated_from_the_border_separates_a_green_backdrop():
    photo, truth = known_shape_photo()
    green = photo.copy()
    green[~truth] = (40, 150, 60)
    lo, hi = estimate_background_range(green)
    s = separate_background(green, SeparationParams(background_hsv_low=lo, background_hsv_high=hi))
    assert iou_score(s.mask_in(truth.shape), truth) > 0.95


def test_sprites_from_folder_reads_png_and_jpg_and_names_unreadable_files(tmp_path):
    photo, truth = known_shape_photo()
    bgr = cv2.cvtColor(photo, cv2.COLOR_RGB2BGR)
    cv2.imwrite(str(tmp_path / "a.png"), bgr)
    cv2.imwrite(str(tmp_path / "b.jpg"), bgr, [cv2.IMWRITE_JPEG_QUALITY, 95])
    (tmp_path / "notes.txt").write_text("ignored")
    sprites = sprites_from_folder(tmp_path)
    assert len(sprites) == 2
    assert all(iou_score(s.mask_in(truth.shape), truth) > 0.95 for s in sprites)
    (tmp_path / "broken.png").write_bytes(b"\x89PNG not really")
    with pytest.raises(PhotoError, match="broken.png"):
        sprites_from_folder(tmp_path)


def test_read_photo_errors_name_the_file(tmp_path):
    with pytest.raises(PhotoError, match="missing.png"):
        read_photo(tmp_path / "missing.png")
    (tmp_path / "x.gif").write_bytes(b"GIF89a")
    with pytest.raises(PhotoError, match=r"x.gif.*suffix"):
        read_photo(tmp_path / "x.gif")
    with pytest.raises(PhotoError, match="does not exist"):
        sprites_from_folder(tmp_path / "nowhere")
