"""Algorithm 2: sprites of true size at the projected position, depth order, mask with image."""
from __future__ import annotations

import numpy as np
import pytest

from afrlift.vision.camera import WindowCamera
from afrlift.vision.compositor import Compositor
from afrlift.vision.frame_style import FrameStyle, StyleRanges
from afrlift.vision.sprite_bank import SpriteBank

from vision_test_helpers import disc_sprite, make_frame

PLAIN = FrameStyle(background="steel", background_seed=0, gain=1.0, tint=(1.0, 1.0, 1.0),
                   light_gradient=0.0, light_angle=0.0, exposure_s=0.0, defocus_px=0.0,
                   noise_sigma=0.0, jpeg_quality=0)


@pytest.mark.parametrize("r_px", [3.0, 6.0, 12.0])
def test_mask_of_one_sprite_has_area_pi_r_squared_at_the_projected_centre(window, small_bank, r_px):
    cam = WindowCamera(window, 160, 100)          # 200 px/m both ways
    comp = Compositor(cam, small_bank)
    for material in ("wood", "paper"):
        for seed in range(4):
            frame = make_frame([0.4], [0.25], [0.1], [r_px / 200.0], material=material)
            _, mask = comp.render(frame, PLAIN, np.random.default_rng(seed))
            area = mask.sum()
            assert abs(area - np.pi * r_px ** 2) <= 0.08 * np.pi * r_px ** 2 + 2, (material, area)
            rows, cols = np.nonzero(mask)
            col, row = cam.window_to_pixels(0.4, 0.25)
            assert abs(cols.mean() + 0.5 - col) < 0.25 * r_px + 1.0
            assert abs(rows.mean() + 0.5 - row) < 0.25 * r_px + 1.0


def test_near_particle_is_drawn_over_far_one_whatever_the_input_order(window):
    bank = SpriteBank({"wood": [disc_sprite((255, 0, 0))], "paper": [disc_sprite((0, 0, 255))]})
    bank_two = SpriteBank({"wood": [disc_sprite((255, 0, 0)), disc_sprite((0, 255, 0))]})
    cam = WindowCamera(window, 160, 100)
    comp = Compositor(cam, bank_two)
    centre = tuple(int(v) for v in cam.window_to_pixels(0.4, 0.25))[::-1]
    # find seeds that give particle 0 sprite 0 (red) and particle 1 sprite 1 (green)
    for seed in range(50):
        idx = np.random.default_rng(seed).integers(0, 2, 2)
        if list(idx) == [0, 1]:
            break
    for depths, expect in (([0.05, 0.2], 0), ([0.2, 0.05], 1)):  # smaller depth = nearer
        frame = make_frame([0.4, 0.4], [0.25, 0.25], depths, [0.03, 0.03])
        img, mask = comp.render(frame, PLAIN, np.random.default_rng(seed))
        px = img[centre].astype(int)
        assert px[0 if expect == 0 else 1] > 150 and px[1 if expect == 0 else 0] < 60, (depths, px)
        assert mask[centre]
    assert bank.materials == ("wood", "paper")


def test_image_away_from_particles_is_the_background(window, small_bank):
    cam = WindowCamera(window, 96, 64)
    comp = Compositor(cam, small_bank)
    frame = make_frame([0.2, 0.6], [0.2, 0.3], [0.1, 0.2], [0.03, 0.015])
    bg = np.full((64, 96, 3), 100.0, np.float32)
    img, mask = comp.render(frame, PLAIN, np.random.default_rng(0), background=bg)
    far = ~np.pad(mask, 3)[:, :]
    import cv2
    far = ~cv2.dilate(mask.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    assert (img[far] == 100).all()
    assert mask.any() and (img[mask] != 100).any(axis=-1).mean() > 0.9


def test_motion_blur_smears_along_the_velocity(window):
    bank = SpriteBank({"wood": [disc_sprite((250, 250, 250))]})
    cam = WindowCamera(window, 160, 100)
    comp = Compositor(cam, bank)
    bg = np.zeros((100, 160, 3), np.float32)

    def extent(vu, vw, exposure):
        style = FrameStyle(**{**PLAIN.__dict__, "exposure_s": exposure})
        frame = make_frame([0.4], [0.25], [0.1], [0.015], vu=[vu], vw=[vw])
        img, _ = comp.render(frame, style, np.random.default_rng(0), background=bg)
        rows, cols = np.nonzero(img[..., 0] > 5)
        return cols.max() - cols.min(), rows.max() - rows.min()

    still = extent(2.0, 0.0, 0.0)
    # 2 m/s * 10 ms = 2 cm = 4 px at 200 px/m, along the velocity only
    horizontal = extent(2.0, 0.0, 0.01)
    vertical = extent(0.0, 2.0, 0.01)
    assert horizontal[0] - still[0] >= 3 and abs(horizontal[1] - still[1]) <= 1
    assert vertical[1] - still[1] >= 3 and abs(vertical[0] - still[0]) <= 1


def test_rendering_is_deterministic_in_the_generator_and_clips_at_the_border(window, small_bank):
    cam = WindowCamera(window, 96, 64)
    comp = Compositor(cam, small_bank)
    frame = make_frame([0.0, 0.8, 0.4, 0.9], [0.0, 0.5, 0.25, 0.25], [0.1, 0.2, 0.05, 0.1],
                       [0.03, 0.03, 0.005, 0.03], vu=[1, -1, 0.5, 0], vw=[-1, 0, 0.5, 0])
    style = StyleRanges.training().sample(np.random.default_rng(1))
    a = comp.render(frame, style, np.random.default_rng(7))
    b = comp.render(frame, style, np.random.default_rng(7))
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert a[1][-1, 0] and a[1][0, -1]  # corner particles (lower left, upper right) are clipped in
    empty = make_frame([], [], [], [])
    img, mask = comp.render(empty, style, np.random.default_rng(0))
    assert img.shape == (64, 96, 3) and not mask.any()


def test_unknown_material_is_rejected(window, small_bank):
    comp = Compositor(WindowCamera(window, 32, 32), small_bank)
    with pytest.raises(ValueError, match=r"material must be one of .*'glass'"):
        comp.render(make_frame([0.1], [0.1], [0.1], [0.01], material="glass"), PLAIN,
                    np.random.default_rng(0))


def test_shifted_style_ranges_lie_outside_the_training_ones():
    tr, sh = StyleRanges.training(), StyleRanges.shifted()
    assert not set(tr.backgrounds) & set(sh.backgrounds)
    assert sh.noise_sigma[0] >= tr.noise_sigma[1] and sh.exposure_s[0] >= tr.exposure_s[1]
    assert sh.jpeg_quality[1] <= tr.jpeg_quality[0] and sh.defocus_px[0] >= tr.defocus_px[1]
    with pytest.raises(ValueError, match=r"StyleRanges.noise_sigma.*low <= high"):
        StyleRanges(**{**tr.__dict__, "noise_sigma": (5.0, 1.0)})
