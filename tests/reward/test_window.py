"""The reward window and red region come from the scene geometry through the camera."""
import dataclasses

import numpy as np
import pytest
from reward_fixtures import GEOMETRY

from afrlift.reward import PixelBox, draw_regions, regions_for_mask, reward_regions
from afrlift.vision.camera import WindowCamera


def test_reward_window_projects_from_scene_metres_to_pixels():
    r = reward_regions(WindowCamera(GEOMETRY, 200, 100))
    # x 0.1..0.9 m -> cols 20..180; z 0.45..0.05 m -> rows (0.5-0.45)*200=10 .. 90
    assert r.window == PixelBox(20, 180, 10, 90)
    # red: x 0.1..0.4 -> cols 20..80; z 0.2..0.05 -> rows 60..90 (bottom left of the window)
    assert r.red == PixelBox(20, 80, 60, 90)


def test_regions_scale_with_the_mask_resolution():
    r = regions_for_mask(GEOMETRY, (50, 100))
    assert r.window == PixelBox(10, 90, 5, 45) and r.red == PixelBox(10, 40, 30, 45)


def test_red_region_is_clipped_to_the_reward_window():
    g = dataclasses.replace(GEOMETRY, fallback_region=(0.0, 0.4, 0.0, 0.2))
    assert reward_regions(WindowCamera(g, 200, 100)).red == PixelBox(20, 80, 60, 90)


def test_geometry_outside_the_image_is_an_error():
    g = dataclasses.replace(GEOMETRY, reward_window=(2.0, 3.0, 0.1, 0.2))
    with pytest.raises(ValueError, match="reward_window"):
        reward_regions(WindowCamera(g, 200, 100))
    g = dataclasses.replace(GEOMETRY, fallback_region=(0.95, 0.99, 0.0, 0.2))
    with pytest.raises(ValueError, match="fallback_region"):
        reward_regions(WindowCamera(g, 200, 100))


def test_overlay_outlines_window_green_and_red_region_red():
    r = reward_regions(WindowCamera(GEOMETRY, 200, 100))
    img = draw_regions(np.zeros((100, 200), bool), r, thickness=1)
    assert img.shape == (100, 200, 3) and img.dtype == np.uint8
    assert tuple(img[10, 100]) == (0, 200, 0)       # top edge of the window
    assert tuple(img[89, 50]) == (220, 0, 0)        # bottom edge of the red region
    assert tuple(img[50, 100]) == (0, 0, 0)         # inside: untouched
