"""Shared fixtures of the vision tests: a small sprite bank, a window, one CPU thread."""
from __future__ import annotations

import pathlib
import sys

import pytest

try:
    import afrlift  # noqa: F401
except ImportError:  # running from a checkout without `pip install -e .`
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "python"))

import torch  # noqa: E402

from afrlift.elevator.frames import WindowGeometry  # noqa: E402
from afrlift.vision.sprite_bank import SpriteBank, procedural_sprite_bank  # noqa: E402

torch.set_num_threads(1)  # the test machine's cores are shared


@pytest.fixture(scope="session")
def small_bank() -> SpriteBank:
    return procedural_sprite_bank(6, seed=0, photo_size=96)


@pytest.fixture()
def window() -> WindowGeometry:
    return WindowGeometry(x_min=0.0, x_max=0.8, z_min=0.0, z_max=0.5, lip_x=0.5, lip_z=0.2,
                          reward_window=(0.0, 0.8, 0.0, 0.5), fallback_region=(0.0, 0.5, 0.0, 0.2))
