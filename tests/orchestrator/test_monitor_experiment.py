"""+experiment=monitor: the Hydra app hands a folder of camera frames to afrlift.monitor."""
from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
import torch

from afrlift.vision.checkpoint import save_checkpoint
from afrlift.vision.models import build_model
from orchestrator.pipeline import run

from conftest import compose_cfg


def _inputs(tmp_path):
    frames = tmp_path / "camera"
    frames.mkdir()
    rng = np.random.default_rng(0)
    for k in range(3):
        cv2.imwrite(str(frames / f"{k:03d}.png"), rng.integers(0, 255, (120, 90, 3), dtype=np.uint8))
    torch.manual_seed(0)
    model = build_model("unet", widths=[4, 4, 8, 8])
    ckpt = tmp_path / "best.pt"
    save_checkpoint(ckpt, {"model_name": "unet", "model_config": model.config, "model_state": model.state_dict(),
                           "preprocess": {"median_ksize": 0}, "threshold": 0.5, "image_size": [64, 32], "amp": {}})
    return frames, ckpt


def test_monitor_experiment_runs_the_monitor_on_a_folder_of_frames(tmp_path):
    frames, ckpt = _inputs(tmp_path)
    cfg = compose_cfg(["+experiment=monitor", "progress=false", f"monitor.input={frames}",
                       f"monitor.checkpoint={ckpt}", "monitor.window_corners=[[5,4],[84,6],[80,115],[8,112]]",
                       "monitor.belt_speed=1.2"], tmp_path / "cache")
    metric = run(cfg, out_dir=tmp_path / "out", base_dir=tmp_path)
    assert math.isfinite(metric)
    out = tmp_path / "out" / "monitor"
    for name in ("terms.csv", "reward.png", "report.html", "summary.json", "overlay.mp4", "masks/00002.png"):
        assert (out / name).is_file(), name
    assert cv2.imread(str(out / "masks" / "00000.png"), cv2.IMREAD_GRAYSCALE).shape == (64, 32)


def test_monitor_experiment_without_an_input_names_the_missing_key(tmp_path):
    cfg = compose_cfg(["+experiment=monitor"], tmp_path / "cache")
    with pytest.raises(ValueError, match=r"monitor\.input must be a path or URL, got ''"):
        run(cfg, out_dir=tmp_path / "out", base_dir=tmp_path)


def test_monitor_section_has_every_monitor_config_field_but_the_two_the_plan_gives():
    import dataclasses
    from afrlift.monitor import MonitorConfig
    from orchestrator.schema import MonitorSchema
    library = [f.name for f in dataclasses.fields(MonitorConfig)]
    assert [f.name for f in dataclasses.fields(MonitorSchema)] == [n for n in library if n not in ("geometry", "reward")]
    defaults = MonitorSchema()
    assert (defaults.input, defaults.checkpoint, defaults.window_corners) == ("", "", [])
    assert defaults.overlay_max_width == MonitorConfig.__dataclass_fields__["overlay_max_width"].default == 960
