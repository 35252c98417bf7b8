"""Training (Table 1): it learns, checkpoints atomically and safely, resumes exactly, stops early."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
import torch

from afrlift.vision.checkpoint import CheckpointError, load_checkpoint
from afrlift.vision.train import random_crops, train
from afrlift.vision.train_config import TrainConfig


class Discs(torch.utils.data.Dataset):
    """Bright discs of random size on a noisy dark background; mask = the discs."""

    def __init__(self, n: int, seed: int, size: int = 32) -> None:
        rng = np.random.default_rng(seed)
        yy, xx = np.mgrid[0:size, 0:size]
        imgs, masks = [], []
        for _ in range(n):
            m = np.zeros((size, size), bool)
            for _ in range(rng.integers(1, 4)):
                cy, cx, r = rng.uniform(4, size - 4), rng.uniform(4, size - 4), rng.uniform(2, 7)
                m |= (yy - cy) ** 2 + (xx - cx) ** 2 <= r * r
            img = rng.normal(0.25, 0.08, (3, size, size)) + 0.5 * m
            imgs.append(np.clip(img, 0, 1)); masks.append(m[None])
        self.images = torch.tensor(np.array(imgs), dtype=torch.float32)
        self.masks = torch.tensor(np.array(masks), dtype=torch.float32)

    def __len__(self):
        return len(self.images)

    def __getitem__(self, i):
        return self.images[i], self.masks[i]


@pytest.fixture(scope="module")
def data():
    return Discs(24, seed=0), Discs(8, seed=1)


def cfg(**kw) -> TrainConfig:
    base = dict(model="unet", model_kwargs={"width": 4, "depth": 2}, epochs=4, batch_size=4, lr=1e-2,
                amp="off", num_threads=1, progress=False, seed=0, lr_schedule="cosine", time_limit_s=0.0)
    base.update(kw)
    return TrainConfig(**base)


def test_training_learns_discs_and_writes_checkpoints_history_and_plots(tmp_path, data):
    res = train(cfg(epochs=6), *data, tmp_path)
    h = res.history
    assert len(h) == 6 and res.stopped_because == "max_epochs"
    assert h[-1]["train_loss"] < 0.6 * h[0]["train_loss"]
    assert res.best_dice > 0.8
    for name in ("best.pt", "last.pt", "history.json", "loss.png", "dice.png", "config.json"):
        assert (tmp_path / name).is_file(), name
    assert (tmp_path / "loss.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.tmp"))
    state = load_checkpoint(tmp_path / "best.pt")      # weights_only=True inside
    assert state["epoch"] == res.best_epoch and state["best_dice"] == pytest.approx(res.best_dice)
    assert json.loads((tmp_path / "history.json").read_text())[-1]["epoch"] == 6


def test_resumed_run_continues_exactly_as_an_uninterrupted_one(tmp_path, data):
    full = train(cfg(epochs=4, model="transunet",
                     model_kwargs={"widths": (4, 4, 8), "embed_dim": 8, "num_heads": 2, "mlp_dim": 16,
                                   "decoder_width": 8, "dropout": 0.1}), *data, tmp_path / "a")
    c = cfg(epochs=4, model="transunet",
            model_kwargs={"widths": (4, 4, 8), "embed_dim": 8, "num_heads": 2, "mlp_dim": 16,
                          "decoder_width": 8, "dropout": 0.1})
    part = train(c, *data, tmp_path / "b", max_epochs_this_call=2)
    assert part.stopped_because == "interrupted" and part.epochs_run == 2
    resumed = train(c, *data, tmp_path / "b")
    a = load_checkpoint(tmp_path / "a" / "last.pt")["model_state"]
    b = load_checkpoint(tmp_path / "b" / "last.pt")["model_state"]
    assert all(torch.equal(a[k], b[k]) for k in a)
    keys = ("train_loss", "test_loss", "test_dice", "lr")
    assert [[r[k] for k in keys] for r in full.history] == [[r[k] for k in keys] for r in resumed.history]


def test_resume_with_a_different_config_is_refused_naming_the_key(tmp_path, data):
    train(cfg(epochs=1), *data, tmp_path)
    with pytest.raises(ValueError, match=r"config keys \['lr'\] differ"):
        train(cfg(epochs=1, lr=5e-3), *data, tmp_path)


def test_early_stopping_after_patience_epochs_without_a_better_test_dice(tmp_path, data):
    # min_delta = 1: after the first epoch nothing can count as better
    res = train(cfg(epochs=20, patience=2, min_delta=1.0), *data, tmp_path)
    assert res.stopped_because == "early_stopping" and res.epochs_run == 3 and res.best_epoch == 1


def test_time_limit_stops_before_an_epoch_that_would_overrun(tmp_path, data):
    res = train(cfg(epochs=50, time_limit_s=1e-6), *data, tmp_path)
    assert res.stopped_because == "time_limit" and res.epochs_run == 1


def _bench_cpu_bf16():
    """tools/bench_cpu_bf16.py as a module (the probe is a tool, not part of the library)."""
    import importlib.util
    import pathlib
    path = pathlib.Path(__file__).resolve().parents[2] / "tools" / "bench_cpu_bf16.py"
    spec = importlib.util.spec_from_file_location("bench_cpu_bf16", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_cpu_bf16_measurement_reports_both_timings_without_touching_the_model(data):
    from afrlift.vision.models import UNet
    measure_cpu_bf16 = _bench_cpu_bf16().measure_cpu_bf16
    torch.manual_seed(0)
    m = UNet(width=4, depth=2)
    before = {k: v.clone() for k, v in m.state_dict().items()}
    t = measure_cpu_bf16(m, data[0].images[:4], data[0].masks[:4], steps=1)
    assert t["fp32_s_per_step"] > 0 and t["bf16_s_per_step"] > 0
    assert all(torch.equal(before[k], v) for k, v in m.state_dict().items())


def test_config_errors_name_key_value_and_range():
    with pytest.raises(ValueError, match=r"TrainConfig.lr must be a number in \(0.0, 1.0\], got -1"):
        TrainConfig(lr=-1)
    with pytest.raises(ValueError, match=r"TrainConfig.lr_schedule must be one of .*'linear'"):
        TrainConfig(lr_schedule="linear")
    with pytest.raises(ValueError, match=r"model_kwargs key for unet.*'heads'"):
        TrainConfig(model_kwargs={"heads": 2})
    with pytest.raises(ValueError, match=r"unknown TrainConfig keys \['bogus'\]"):
        TrainConfig.from_dict({"bogus": 1})
    assert TrainConfig.article_unet().model_kwargs == {"width": 64}
    assert TrainConfig.article_transunet().lr == 1e-4


def test_damaged_checkpoint_is_reported(tmp_path):
    p = tmp_path / "x.pt"
    p.write_bytes(b"nope")
    with pytest.raises(CheckpointError, match="corrupt"):
        load_checkpoint(p)
    with pytest.raises(CheckpointError, match="does not exist"):
        load_checkpoint(tmp_path / "missing.pt")


def test_cosine_time_schedule_anneals_over_the_time_limit(tmp_path, data):
    res = train(cfg(epochs=3, lr_schedule="cosine_time", time_limit_s=3600.0, lr_min=1e-5), *data, tmp_path)
    lrs = [row["lr"] for row in res.history]
    # a few seconds of an hour: still close to the starting lr, and falling
    assert 0.99e-2 < lrs[0] <= 1e-2 and lrs[-1] <= lrs[0]
    with pytest.raises(ValueError, match=r"'cosine_time' needs TrainConfig.time_limit_s > 0, got 0.0"):
        TrainConfig(lr_schedule="cosine_time", time_limit_s=0.0)


def test_cpu_clock_counts_this_process_and_both_clocks_are_recorded(tmp_path, data):
    res = train(cfg(epochs=50, time_limit_s=1e-6, time_clock="cpu"), *data, tmp_path)
    assert res.stopped_because == "time_limit" and res.epochs_run == 1
    row = res.history[0]
    assert row["epoch_cpu_seconds"] > 0 and row["epoch_seconds"] > 0
    assert res.train_cpu_seconds == pytest.approx(row["train_cpu_seconds"])
    with pytest.raises(ValueError, match=r"TrainConfig.time_clock must be one of .*'gpu'"):
        TrainConfig(time_clock="gpu")


def test_cosine_time_cuts_the_last_epoch_at_the_budget(tmp_path, data):
    big = Discs(400, seed=2)    # an epoch far longer than the budget
    res = train(cfg(epochs=5, lr_schedule="cosine_time", time_limit_s=0.5, batch_size=2), big, data[1], tmp_path)
    assert res.stopped_because == "time_limit" and res.epochs_run == 1
    row = res.history[0]
    assert 0 < row["epoch_images"] < 400
    assert row["train_seconds"] < 5.0


def test_foreground_crops_hold_the_one_material_pixel_and_plain_crops_are_inside_the_frame():
    x = torch.arange(2 * 3 * 40 * 64, dtype=torch.float32).reshape(2, 3, 40, 64)
    y = torch.zeros(2, 1, 40, 64)
    y[0, 0, 37, 5] = 1.0                      # near a corner: the crop must be clamped
    y[1, 0, 2, 60] = 1.0
    gen = torch.Generator().manual_seed(0)
    for _ in range(20):
        xc, yc = random_crops(x, y, (16, 32), 1.0, gen)
        assert xc.shape == (2, 3, 16, 32) and yc.shape == (2, 1, 16, 32)
        assert yc.sum(dim=(1, 2, 3)).tolist() == [1.0, 1.0]
        # the image crop is the same window as the mask crop: x is an index ramp
        for b in range(2):
            top, left = divmod(int(xc[b, 0, 0, 0]) - b * 3 * 40 * 64, 64)
            assert torch.equal(xc[b], x[b, :, top:top + 16, left:left + 32])
            assert torch.equal(yc[b], y[b, :, top:top + 16, left:left + 32])
    tops = set()
    for _ in range(50):
        xc, _ = random_crops(x, y, (16, 32), 0.0, gen)
        top, left = divmod(int(xc[0, 0, 0, 0]), 64)
        assert 0 <= top <= 40 - 16 and 0 <= left <= 64 - 32
        tops.add(top)
    assert len(tops) > 5                       # plain crops are spread over the frame
    a = random_crops(x, y, (16, 32), 0.5, torch.Generator().manual_seed(3))
    b = random_crops(x, y, (16, 32), 0.5, torch.Generator().manual_seed(3))
    assert torch.equal(a[0], b[0])             # seeded: the same crops again


def test_training_on_crops_learns_and_is_scored_on_whole_frames(tmp_path):
    train_set, test_set = Discs(24, seed=0, size=64), Discs(8, seed=1, size=64)
    res = train(cfg(epochs=8, crop_size=(32, 32), crop_foreground=0.5), train_set, test_set, tmp_path)
    assert res.best_dice > 0.8                 # scored on the 64 x 64 test frames


def test_crop_config_errors_name_the_key():
    with pytest.raises(ValueError, match=r"TrainConfig.crop_size must be None or \(height, width\).*\(100, 160\)"):
        TrainConfig(crop_size=(100, 160))
    with pytest.raises(ValueError, match=r"TrainConfig.crop_size needs model 'unet'"):
        TrainConfig(model="transunet", model_kwargs={}, crop_size=(96, 160))
    with pytest.raises(ValueError, match=r"TrainConfig.crop_foreground"):
        TrainConfig(crop_foreground=1.5)
    assert TrainConfig(crop_size=[96, 160]).to_dict()["crop_size"] == [96, 160]


def test_soft_dice_loss_known_answers():
    from afrlift.vision.train import soft_dice_loss
    t = torch.zeros(2, 1, 4, 4)
    t[0, 0, :2, :2] = 1.0                                        # 4 material pixels in all
    sure = torch.where(t > 0, 30.0, -30.0)
    assert float(soft_dice_loss(sure, t)) == pytest.approx(0.0, abs=1e-6)
    half = torch.zeros_like(t)                                   # p = 0.5 everywhere
    # 1 - (2 * 0.5 * 4 + 1) / (0.5 * 32 + 4 + 1) = 1 - 5 / 21
    assert float(soft_dice_loss(half, t)) == pytest.approx(1 - 5 / 21)
    with pytest.raises(ValueError, match="dice_weight"):
        TrainConfig(dice_weight=-1.0)


def test_step_budget_ends_the_run_after_exactly_that_many_optimizer_steps(tmp_path, data):
    # 24 images, batch 4: 6 steps an epoch, so 15 steps end mid-way through the third epoch
    res = train(cfg(epochs=30, steps=15, lr_schedule="cosine_steps", lr=1e-2, lr_min=1e-4), *data, tmp_path)
    assert res.stopped_because == "step_budget" and res.steps_done == 15 and res.epochs_run == 3
    assert [r["steps_done"] for r in res.history] == [6, 12, 15]
    assert res.history[-1]["epoch_images"] == 12
    # cosine over the steps: the last step's lr is the cosine at 14/15 of the way
    expect = 1e-4 + (1e-2 - 1e-4) * 0.5 * (1 + math.cos(math.pi * 14 / 15))
    assert res.history[-1]["lr"] == pytest.approx(expect)


def test_step_budget_trains_the_same_network_whatever_the_clock_and_across_resumes(tmp_path, data):
    c = cfg(epochs=30, steps=15, lr_schedule="cosine_steps", time_limit_s=3600.0, time_clock="wall")
    a = train(c, *data, tmp_path / "a")
    b = train(c.replace(time_clock="cpu"), *data, tmp_path / "b")
    part = train(c, *data, tmp_path / "c", max_epochs_this_call=1)
    assert part.stopped_because == "interrupted"
    d = train(c, *data, tmp_path / "c")
    sa, sb, sd = (load_checkpoint(p / "last.pt")["model_state"] for p in (tmp_path / "a", tmp_path / "b", tmp_path / "c"))
    assert all(torch.equal(sa[k], sb[k]) and torch.equal(sa[k], sd[k]) for k in sa)
    assert a.steps_done == b.steps_done == d.steps_done == 15


def test_budget_ending_on_an_epoch_boundary_stops_without_an_empty_epoch(tmp_path, data):
    res = train(cfg(epochs=30, steps=12, lr_schedule="cosine_steps"), *data, tmp_path)
    assert res.stopped_because == "step_budget" and res.epochs_run == 2 and res.steps_done == 12


def test_cosine_steps_needs_a_step_budget():
    with pytest.raises(ValueError, match=r"'cosine_steps' needs TrainConfig.steps > 0, got 0"):
        TrainConfig(lr_schedule="cosine_steps", steps=0)
    with pytest.raises(ValueError, match=r"TrainConfig.steps must be an integer"):
        TrainConfig(steps=-1)


def test_every_epoch_logs_its_losses_and_dice(tmp_path, data, caplog):
    import logging
    with caplog.at_level(logging.INFO, logger="afrlift.vision.train"):
        train(cfg(epochs=2), *data, tmp_path)
    lines = [r.getMessage() for r in caplog.records if r.getMessage().startswith("epoch ")]
    assert len(lines) == 2 and all("losses/train" in s and "losses/test" in s and "test/dice" in s for s in lines)


def test_tensorboard_scalars_per_epoch_equal_the_logged_losses(tmp_path, data, caplog):
    pytest.importorskip("tensorboard")
    import logging
    import re
    from afrlift.scalar_log import read_scalars
    extra = {"shifted": Discs(4, seed=5)}
    with caplog.at_level(logging.INFO, logger="afrlift.vision.train"):
        res = train(cfg(epochs=2, tensorboard=True), *data, tmp_path, extra_sets=extra)
    scalars = read_scalars(tmp_path / "tensorboard")
    logged = [tuple(float(v) for v in re.search(r"losses/train (\S+) losses/test (\S+)", r.getMessage()).groups())
              for r in caplog.records if r.getMessage().startswith("epoch ")]
    assert [step for step, _ in scalars["losses/train"]] == [1, 2]
    for tag, key, column in (("losses/train", "train_loss", 0), ("losses/test", "test_loss", 1)):
        values = [v for _, v in scalars[tag]]
        assert values == pytest.approx([row[key] for row in res.history], rel=1e-6)   # float32 in the file
        assert [round(v, 4) for v in values] == pytest.approx([line[column] for line in logged], abs=1e-4)
    assert [v for _, v in scalars["test/dice"]] == pytest.approx([row["test_dice"] for row in res.history], rel=1e-6)
    assert [v for _, v in scalars["shifted/dice"]] == pytest.approx([row["shifted_dice"] for row in res.history],
                                                                    rel=1e-6)
    assert [v for _, v in scalars["charts/lr"]] == pytest.approx([row["lr"] for row in res.history], rel=1e-6)


def test_without_tensorboard_no_event_files_are_written(tmp_path, data):
    train(cfg(epochs=1), *data, tmp_path)
    assert not (tmp_path / "tensorboard").exists()


def test_cpu_amp_auto_follows_the_cpu_bf16_instructions_without_timing(tmp_path, data, monkeypatch):
    import afrlift.vision.amp as amp
    cpu = torch.device("cpu")
    monkeypatch.setattr(amp, "cpu_bf16_instructions", lambda: ())
    assert amp.choose_amp(cfg(amp="auto"), cpu, {}) == (
        None, {"device": "cpu", "dtype": "float32", "reason": "no bf16 instructions on this CPU"})
    monkeypatch.setattr(amp, "cpu_bf16_instructions", lambda: ("avx512_bf16",))
    dtype, info = amp.choose_amp(cfg(amp="auto"), cpu, {})
    assert dtype == torch.bfloat16 and info["reason"] == "CPU bf16 instructions: avx512_bf16"
    # a resumed run keeps the decision its checkpoint recorded, whatever this CPU has
    kept = {"device": "cpu", "dtype": "float32", "reason": "no bf16 instructions on this CPU"}
    assert amp.choose_amp(cfg(amp="auto"), cpu, kept) == (None, kept)
    assert amp.choose_amp(cfg(amp="on"), cpu, kept)[0] == torch.bfloat16
    assert amp.choose_amp(cfg(amp="off"), cpu, {})[0] is None
    res = train(cfg(epochs=1, amp="auto"), *data, tmp_path)
    assert res.amp["dtype"] == "bfloat16" and json.loads((tmp_path / "config.json").read_text())["amp"] == res.amp
