"""Domain randomisation: every background family, the distractors, the camera's effects, and a
shifted set outside the training ranges on every axis."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from afrlift.vision.backgrounds import _flakes, _plate, casing_background
from afrlift.vision.camera import WindowCamera
from afrlift.vision.camera_effects import apply_camera, camera_pose, glare_band, lighting, sensor
from afrlift.vision.compositor import Compositor
from afrlift.vision.distractors import DISTRACTOR_KINDS, draw_distractors
from afrlift.vision.frame_style import BACKGROUND_FAMILIES, FrameStyle, StyleRanges
from afrlift.vision.sprite_bank import SpriteBank

from vision_test_helpers import disc_sprite, make_frame

PLAIN = FrameStyle(background="steel", background_seed=0, gain=1.0, tint=(1.0, 1.0, 1.0),
                   light_gradient=0.0, light_angle=0.0, exposure_s=0.0, defocus_px=0.0,
                   noise_sigma=0.0, jpeg_quality=0)


def test_training_and_shifted_ranges_are_disjoint_on_every_axis():
    tr, sh = StyleRanges.training(), StyleRanges.shifted()
    assert tr.overlapping_axes(sh) == []
    assert StyleRanges.plain().overlapping_axes(tr) != []      # a range inside training overlaps
    assert set(tr.backgrounds) | set(sh.backgrounds) == set(BACKGROUND_FAMILIES)
    rng = np.random.default_rng(0)
    for _ in range(200):                                       # and so are the draws
        a, b = tr.sample(rng), sh.sample(rng)
        assert abs(np.log(a.gain)) <= 0.30 <= abs(np.log(b.gain))
        assert abs(a.rotation_deg) <= 3.0 <= abs(b.rotation_deg)
        assert abs(np.log(a.gamma)) <= 0.25 <= abs(np.log(b.gamma))
        assert a.jpeg_quality >= 70 > b.jpeg_quality and a.distractors <= 4 < b.distractors
    with pytest.raises(ValueError, match=r"StyleRanges.glare\[1\] must be a number in \[0.0, 0.9\]"):
        StyleRanges(**{**tr.__dict__, "glare": (0.0, 1.5)})


def test_plate_relief_is_ribs_along_one_axis_or_tread_lozenges():
    ribs = 0
    for seed in range(20):
        relief = _plate(np.random.default_rng(seed), 96, 128)
        assert relief.shape == (96, 128) and 0.6 < relief.min() and relief.max() < 1.5
        if np.allclose(relief, relief[:1]) or np.allclose(relief, relief[:, :1]):
            ribs += 1                                     # a rib is constant along its length
        else:                                             # tread: raised lozenges on a flat sheet
            assert np.mean(np.isclose(relief, 1.0)) > 0.3
    assert 4 <= ribs <= 16                                # both kinds are drawn


def test_flakes_are_connected_cells_with_cracks_on_their_edges():
    label, crack = _flakes(np.random.default_rng(3), 96, 128)
    for k in np.unique(label):                            # Voronoi cells are convex: one piece each
        assert cv2.connectedComponents((label == k).astype(np.uint8))[0] == 2
    edge = np.zeros(label.shape, bool)
    edge[:, 1:] |= label[:, 1:] != label[:, :-1]
    edge[1:] |= label[1:] != label[:-1]
    far = ~cv2.dilate(edge.astype(np.uint8), np.ones((13, 13), np.uint8)).astype(bool)   # 6 px away
    assert crack[edge].mean() > 0.5 and crack[far].max() == 0.0


@pytest.mark.parametrize("family", BACKGROUND_FAMILIES)
def test_every_background_family_is_deterministic_in_its_seed_and_in_range(family):
    a = casing_background(family, 3, 64, 48)
    assert a.shape == (64, 48, 3) and a.dtype == np.float32 and 0 <= a.min() and a.max() <= 255
    assert np.array_equal(a, casing_background(family, 3, 64, 48))
    assert not np.array_equal(a, casing_background(family, 4, 64, 48))


def test_families_differ_in_colour_and_texture():
    means = {f: np.mean([casing_background(f, s, 48, 48).mean(axis=(0, 1)) for s in range(6)], axis=0)
             for f in BACKGROUND_FAMILIES}
    hues = np.array([casing_background("noise", s, 32, 32).mean(axis=(0, 1)) for s in range(30)])
    assert hues.std(axis=0).min() > 15          # the noise family takes any hue
    assert len({tuple(np.round(v, -1)) for v in means.values()}) == len(BACKGROUND_FAMILIES)


def test_distractors_are_drawn_and_never_enter_the_mask(window):
    bank = SpriteBank({"wood": [disc_sprite((200, 120, 40))]})
    comp = Compositor(WindowCamera(window, 160, 100), bank)
    frame = make_frame([0.3, 0.5], [0.2, 0.3], [0.1, 0.2], [0.02, 0.03])
    clean, m0 = comp.render(frame, PLAIN, np.random.default_rng(0))
    busy, m1 = comp.render(frame, FrameStyle(**{**PLAIN.__dict__, "distractors": 6}), np.random.default_rng(0))
    assert np.array_equal(m0, m1) and not np.array_equal(clean, busy)
    for kind in DISTRACTOR_KINDS:                 # each kind changes the casing on its own
        img = np.full((60, 80, 3), 100.0, np.float32)
        rng = np.random.default_rng(1)
        from afrlift.vision import distractors as d
        d._DRAW[kind](img, rng)
        assert (np.abs(img - 100.0) > 5).any(), kind
    with pytest.raises(ValueError, match=r"n must be >= 0 distractors, got -1"):
        draw_distractors(np.zeros((8, 8, 3), np.float32), -1, np.random.default_rng(0))


def test_camera_roll_moves_image_and_mask_together():
    img = np.zeros((81, 121, 3), np.float32)
    mask = np.zeros((81, 121), bool)
    cv2.circle(img, (100, 40), 6, (255, 255, 255), -1)
    cv2.circle(mask.view(np.uint8), (100, 40), 6, 1, -1)
    r_img, r_mask = camera_pose(img, mask, 10.0, 1.0)
    bright = r_img[..., 0] > 127
    # the disc centre turns by 10 degrees about the centre (60, 40): anticlockwise on screen
    a = np.deg2rad(10.0)
    expect = (60 + 40 * np.cos(a), 40 - 40 * np.sin(a))
    for m in (bright, r_mask):
        rows, cols = np.nonzero(m)
        assert abs(cols.mean() - expect[0]) < 0.5 and abs(rows.mean() - expect[1]) < 0.5
    assert (bright == r_mask).mean() > 0.995
    same = camera_pose(img, mask, 0.0, 1.0)
    assert same[0] is img and same[1] is mask


def test_lighting_glare_and_sensor_do_what_they_say():
    img = np.full((40, 60, 3), 100.0, np.float32)
    style = FrameStyle(**{**PLAIN.__dict__, "warmth": 0.2, "vignette": 0.4})
    lit = lighting(img, style)
    assert lit[20, 30, 0] > lit[20, 30, 1] > lit[20, 30, 2]              # warmer: red up, blue down
    assert lit[0, 0].sum() < lit[20, 30].sum()                           # darker corners
    glare = glare_band(img, 0.5, np.random.default_rng(0))
    assert (glare >= img - 1e-4).all() and glare.max() > 150               # only brighter, clearly
    g = sensor(img, FrameStyle(**{**PLAIN.__dict__, "gamma": 2.0}), np.random.default_rng(0))
    assert g.dtype == np.uint8 and abs(int(g[0, 0, 0]) - round(255 * (100 / 255) ** 0.5)) <= 1
    out, m = apply_camera(img, np.zeros((40, 60), bool), PLAIN, np.random.default_rng(0))
    assert out.dtype == np.uint8 and (out == 100).all() and not m.any()  # neutral style: unchanged


def test_randomised_rendering_keeps_a_particle_mask_of_its_true_area(window, small_bank):
    """Roll and zoom move the mask with the image; the other effects leave it alone."""
    comp = Compositor(WindowCamera(window, 160, 100), small_bank)
    frame = make_frame([0.4], [0.25], [0.1], [0.04])
    areas = []
    rng = np.random.default_rng(5)
    for k in range(10):
        style = StyleRanges.training().sample(rng)
        _, mask = comp.render(frame, style, np.random.default_rng(k))
        areas.append(mask.sum() / style.scale ** 2)
    assert np.allclose(areas, np.pi * 8.0 ** 2, rtol=0.12)


def test_the_render_key_holds_the_style_ranges(monkeypatch):
    from afrlift.vision import frame_style
    from afrlift.vision.record_frames import RenderSpec
    spec = RenderSpec(width=32, height=64, sprites_per_material=2, sprite_seed=0, sprite_cache="x")
    assert spec.key_dict()["ranges"] == StyleRanges.training().to_dict()
    assert RenderSpec(**{**spec.__dict__, "style": "shifted"}).key_dict()["ranges"] == StyleRanges.shifted().to_dict()
    before = spec.key_dict()
    narrower = StyleRanges(**{**StyleRanges.training().__dict__, "noise_sigma": (0.0, 4.0)})
    monkeypatch.setattr(frame_style.StyleRanges, "training", classmethod(lambda cls: narrower))
    assert spec.key_dict() != before                      # other ranges render other frames
