"""Damaged or swapped cache files are treated as missing: moved aside (``<name>.corrupt-<n>``),
rebuilt, and the rerun finishes. One test per kind of file: run records (truncated, and copied
onto another key), settled fills, mask caches, sprite banks, segmenter checkpoints (last.pt,
best.pt), the A3C checkpoint and model."""
from __future__ import annotations

import shutil

import numpy as np
import pytest
import torch
from kill_fixtures import synthetic_record

from afrlift.elevator import MeasurementRequest, OutcomeStore, RecordError, RunRecord


def _truncate(path, keep: float = 0.5) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * keep)])


def _counting_store(root, calls):
    return OutcomeStore(root, runner=lambda r: calls.append(r.speed) or synthetic_record(r))


# ---- run records ---------------------------------------------------------------------------
def test_record_copied_onto_another_key_is_detected_and_measured_again(tmp_path):
    calls = []
    store = _counting_store(tmp_path, calls)
    slow, fast = MeasurementRequest(speed=1.0), MeasurementRequest(speed=1.5)
    store.get_or_run(slow)
    store.get_or_run(fast)
    shutil.copyfile(store.path(slow.key()), store.path(fast.key()))  # the 1.0 m/s record, as 1.5
    with pytest.raises(RecordError, match="made for key"):
        RunRecord.load(store.path(fast.key()), key=fast.key())
    assert fast not in store                     # detected: moved aside
    assert (tmp_path / "records" / f"{fast.key()}.npz.corrupt-1").exists()
    rec = store.get_or_run(fast)
    assert calls == [1.0, 1.5, 1.5]
    assert rec.speed == 1.5 and rec.outlet_share == pytest.approx(0.75)  # not 0.5 (1.0 m/s)
    assert store.get(fast).key == fast.key()


def test_truncated_record_is_moved_aside_and_measured_again(tmp_path):
    calls = []
    store = _counting_store(tmp_path, calls)
    req = MeasurementRequest(speed=1.2)
    store.get_or_run(req)
    _truncate(store.path(req.key()))
    assert store.get_or_run(req).outlet_share == pytest.approx(0.6)
    assert calls == [1.2, 1.2]
    assert (tmp_path / "records" / f"{req.key()}.npz.corrupt-1").exists()
    assert store.get(req) is not None and calls == [1.2, 1.2]


def test_store_gives_a_keyless_record_its_key_and_refuses_another_requests(tmp_path):
    import dataclasses
    req = MeasurementRequest(speed=1.1)
    store = OutcomeStore(tmp_path)
    stored = store.put(req, dataclasses.replace(synthetic_record(req), key=""))
    assert stored.key == req.key() == store.get(req).key
    with pytest.raises(ValueError, match="record.key"):
        store.put(req, synthetic_record(MeasurementRequest(speed=1.3)))


# ---- settled fills ---------------------------------------------------------------------------
def test_damaged_or_swapped_settled_fill_is_settled_again(tmp_path, monkeypatch):
    from afrlift.elevator import MaterialConfig, PSD, SceneConfig
    from afrlift.elevator import fill as fill_mod
    settled = []

    def fake_settle(scene, material, psd, mass, seed, dt, threads=1):
        # stands in for the DEM settling run: a fill whose particle masses encode the request
        settled.append(mass)
        n = 5
        return fill_mod.SettledFill(np.zeros(n), np.zeros(n), np.zeros(n), np.full(n, 0.01),
                                    np.full(n, mass / n), mass, 0.5)
    monkeypatch.setattr(fill_mod, "settle_fill", fake_settle)
    args = (SceneConfig(), MaterialConfig(), PSD())

    def get(mass):
        return fill_mod.cached_fill(tmp_path, *args, mass, 0, 1e-5)
    assert get(1.0)[1] and get(2.0)[1] and not get(1.0)[1]
    path = lambda m: tmp_path / f"fill-{fill_mod.fill_key(*args, m, 0, 1e-5)}.npz"  # noqa: E731
    _truncate(path(1.0))
    f, computed = get(1.0)
    assert computed and f.total_mass == pytest.approx(1.0)
    assert path(1.0).with_name(path(1.0).name + ".corrupt-1").exists()
    shutil.copyfile(path(1.0), path(2.0))        # the 1 kg fill under the 2 kg key
    f, computed = get(2.0)
    assert computed and f.total_mass == pytest.approx(2.0)
    assert settled == [1.0, 2.0, 1.0, 2.0]


# ---- masks and sprite banks --------------------------------------------------------------------
def test_damaged_mask_cache_and_sprite_bank_are_rebuilt_with_the_same_masks(tmp_path):
    from afrlift.vision.record_frames import RecordMasks, RenderSpec
    spec = RenderSpec(width=32, height=48, sprites_per_material=3, sprite_seed=0,
                      sprite_cache=str(tmp_path / "sprites"))
    rec = synthetic_record(MeasurementRequest(speed=1.0))
    first = RecordMasks("truth", spec, str(tmp_path / "masks"))(rec)
    mask_file = next((tmp_path / "masks").rglob("*.npz"))
    _truncate(mask_file)
    bank = next((tmp_path / "sprites").iterdir())
    png = next(bank.rglob("*.png"))
    png.write_bytes(b"not a png")
    again = RecordMasks("truth", spec, str(tmp_path / "masks"))(rec)
    assert len(again) == len(first) and all(np.array_equal(a, b) for a, b in zip(first, again))
    assert mask_file.with_name(mask_file.name + ".corrupt-1").exists()
    assert bank.with_name(bank.name + ".corrupt-1").is_dir() and bank.is_dir()
    from afrlift.vision.mask_files import read_masks
    assert all(np.array_equal(a, b) for a, b in zip(read_masks(mask_file), first))


# ---- segmenter checkpoints ---------------------------------------------------------------------
def _train(out, epochs=3):
    import kill_fixtures
    return kill_fixtures.segmenter(str(out), epochs)


def test_damaged_last_or_best_checkpoint_is_moved_aside_and_training_repeats_the_run(tmp_path):
    from afrlift.vision.checkpoint import load_checkpoint
    ref = _train(tmp_path / "ref")
    for name in ("last.pt", "best.pt"):
        out = tmp_path / name
        _train(out)
        _truncate(out / name)
        res = _train(out)                          # resume=True: starts again from epoch 1
        assert res.epochs_run == 3 and (out / f"{name}.corrupt-1").exists()
        assert [r["test_dice"] for r in res.history] == pytest.approx(
            [r["test_dice"] for r in ref.history], abs=1e-6)
        load_checkpoint(out / "best.pt")
        load_checkpoint(out / "last.pt")


# ---- A3C checkpoint and model ---------------------------------------------------------------------
def test_damaged_a3c_checkpoint_restarts_training_with_fresh_logs(tmp_path):
    import kill_fixtures
    from afrlift.control.logs import read_csv
    run = tmp_path / "a3c"
    kill_fixtures.a3c(str(run), 3, start_method="fork")
    _truncate(run / "checkpoint.pt")
    s = kill_fixtures.a3c(str(run), 4, start_method="fork")
    assert (run / "checkpoint.pt.corrupt-1").exists()
    eps = read_csv(run / "episodes.csv")
    assert sorted((int(r["rank"]), int(r["episode"])) for r in eps) == \
        [(r, e) for r in range(2) for e in range(4)]
    assert s["episodes"] == 8 and s["optimizer_steps"] == sum(int(r["updates"]) for r in eps)
    assert len(read_csv(run / "steps.csv")) == s["env_steps"]


def test_damaged_a3c_model_is_reported_with_its_path(tmp_path):
    from afrlift.control.a3c import load_model
    from afrlift.control.net import ActorCritic
    p = tmp_path / "model.pt"
    torch.save(ActorCritic().state_dict(), p)
    load_model(p)
    _truncate(p)
    with pytest.raises(ValueError, match="model.pt"):
        load_model(p)
