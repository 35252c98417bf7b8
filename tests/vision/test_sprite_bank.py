"""Sprite banks: PNG round trip, cache reuse, corrupt and missing files reported by name."""
from __future__ import annotations

import numpy as np
import pytest

from afrlift.vision.sprite_bank import SpriteBank, SpriteBankError, procedural_sprite_bank


def test_bank_round_trips_through_png_files(tmp_path, small_bank):
    small_bank.save(tmp_path / "bank")
    loaded = SpriteBank.load(tmp_path / "bank")
    assert loaded.materials == small_bank.materials
    for m in small_bank.materials:
        for a, b in zip(small_bank.sprites[m], loaded.sprites[m]):
            assert np.array_equal(a.rgba, b.rgba) and np.array_equal(a.mask, b.mask)
    assert not list(tmp_path.glob(".*"))  # no temporary folder left behind
    assert not list((tmp_path / "bank").rglob("*.pkl"))


def test_cached_bank_is_reused(tmp_path):
    a = procedural_sprite_bank(2, seed=4, photo_size=64, cache_dir=tmp_path)
    folders = list(tmp_path.glob("sprites-*"))
    assert len(folders) == 1 and (folders[0] / "bank.json").is_file()
    png = sorted(folders[0].rglob("*.png"))[0]
    mtime = png.stat().st_mtime_ns
    b = procedural_sprite_bank(2, seed=4, photo_size=64, cache_dir=tmp_path)
    assert png.stat().st_mtime_ns == mtime
    assert np.array_equal(a.sprites["wood"][1].rgba, b.sprites["wood"][1].rgba)
    procedural_sprite_bank(2, seed=5, photo_size=64, cache_dir=tmp_path)
    assert len(list(tmp_path.glob("sprites-*"))) == 2  # another seed is another bank


def test_corrupt_and_missing_sprite_files_are_named(tmp_path, small_bank):
    small_bank.save(tmp_path / "bank")
    (tmp_path / "bank" / "wood" / "00001.png").write_bytes(b"garbage")
    (tmp_path / "bank" / "paper" / "00002_mask.png").unlink()
    with pytest.raises(SpriteBankError) as exc:
        SpriteBank.load(tmp_path / "bank")
    msg = str(exc.value)
    assert "wood/00001.png (corrupt" in msg and "paper/00002_mask.png (missing)" in msg


def test_save_refuses_to_overwrite(tmp_path, small_bank):
    small_bank.save(tmp_path / "bank")
    with pytest.raises(FileExistsError):
        small_bank.save(tmp_path / "bank")
