"""The main job's ``monitor`` stage: given a camera input it runs the monitor after the segmenter
(whose checkpoint it uses unless monitor.checkpoint is given) and the report's Fig. 19 shows the
camera's panel beside the shifted set's; without one the stage is skipped and nothing changes."""
from __future__ import annotations

import json
import logging
import pathlib
import re

import cv2
import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from afrlift.monitor import WindowHomography
from afrlift.pipeline.stages import to_run
from afrlift.vision import Segmenter
from afrlift.vision.checkpoint import save_checkpoint
from afrlift.vision.models import build_model
from orchestrator.build import ConfigError, build_plan
from orchestrator.pipeline import run

from conftest import ROOT, TINY, compose_cfg
from test_monitor import CAM, CORNERS, H, W, _render, _window_to_camera, geometry  # noqa: F401 (fixture)

CORNERS_ARG = "monitor.window_corners=" + json.dumps([list(map(int, c)) for c in CORNERS]).replace(" ", "")


def _camera_folder(tmp_path: pathlib.Path, geometry, n: int = 3) -> pathlib.Path:
    """``n`` of the project's own frames (Algorithm 2) as a camera sees them through the known
    perspective warp of CORNERS, one PNG each."""
    hom = WindowHomography(CORNERS, W, H)
    folder = tmp_path / "camera"
    folder.mkdir()
    for k, (img, _) in enumerate(_render(geometry, n)):
        cv2.imwrite(str(folder / f"{k:03d}.png"), cv2.cvtColor(_window_to_camera(img, hom, CAM), cv2.COLOR_RGB2BGR))
    return folder


def _checkpoint(path: pathlib.Path, size: tuple[int, int]) -> pathlib.Path:
    torch.manual_seed(0)
    model = build_model("unet", widths=[4, 4, 8, 8])
    save_checkpoint(path, {"model_name": "unet", "model_config": model.config, "model_state": model.state_dict(),
                           "preprocess": {"median_ksize": 0}, "threshold": 0.5, "image_size": list(size), "amp": {}})
    return path


def _assert_masks_are_the_checkpoints(folder: pathlib.Path, ckpt, out: pathlib.Path) -> None:
    """The monitor's masks are this checkpoint's predictions on the rectified camera frames."""
    seg = Segmenter.from_checkpoint(str(ckpt), num_threads=1)
    h, w = json.loads((out / "summary.json").read_text())["image_size"]
    hom = WindowHomography(CORNERS, w, h)
    frames = [cv2.cvtColor(cv2.imread(str(p)), cv2.COLOR_BGR2RGB) for p in sorted(folder.glob("*.png"))]
    want = seg.predict(np.stack([hom.rectify(f) for f in frames]))
    got = np.stack([cv2.imread(str(out / "masks" / f"{k:05d}.png"), cv2.IMREAD_GRAYSCALE) > 127
                    for k in range(len(frames))])
    assert got.shape == want.shape
    assert (got == want).mean() > 0.999


def _report_links(text: str) -> list[str]:
    return re.findall(r"(?:src|href)=['\"]([^'\"]+)['\"]", text)


def test_a_camera_input_runs_the_monitor_and_its_fig19_panel_joins_the_report(tmp_path, geometry):
    folder = _camera_folder(tmp_path, geometry)
    ckpt = _checkpoint(tmp_path / "given.pt", (H, W))
    cfg = compose_cfg(["+experiment=wood", *TINY, "stages=[monitor,report]", f"monitor.input={folder}",
                       f"monitor.checkpoint={ckpt}", CORNERS_ARG, "monitor.samples=2"], tmp_path / "cache")
    out = tmp_path / "out"
    run(cfg, out_dir=out, base_dir=tmp_path)
    mon = out / "monitor"
    summary = json.loads((mon / "summary.json").read_text())
    assert summary["n_frames"] == 3 and summary["image_size"] == [H, W]
    _assert_masks_are_the_checkpoints(folder, ckpt, mon)
    # the camera's panel in the report's figures, the same file as the monitor's
    fig = out / "figures" / "fig19_monitor.png"
    assert fig.read_bytes() == (mon / "fig19_monitor.png").read_bytes()
    assert cv2.imread(str(fig)).shape[0] > 2 * 200           # two sample frames, one row each
    text = (out / "report.html").read_text()
    assert '<img src="figures/fig19_monitor.png"' in text and "Fig. 19 on the camera" in text
    for link in ("monitor/report.html", "monitor/terms.csv", "monitor/reward.png"):
        assert link in _report_links(text), link
    for link in _report_links(text):
        if not link.startswith("http"):
            assert (out / link).is_file(), link
    # the report's numbers are the monitor's
    assert f"mean R {summary['mean_reward']:+.3f}" in text and "3 frames of" in text
    assert str(ckpt) in text
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["stages"]["monitor"]["n_frames"] == 3 and set(metrics["stages"]) == {"monitor"}


def test_without_a_camera_input_the_monitor_stage_is_skipped(tmp_path, caplog):
    plan = build_plan(OmegaConf.to_container(compose_cfg(["+experiment=wood", *TINY], tmp_path), resolve=True), ROOT)
    assert "monitor" in plan.stages and plan.monitor is None
    with caplog.at_level(logging.INFO, logger="afrlift.pipeline"):
        names = [s.NAME for s in to_run(plan)]
    assert names == ["fill", "dataset", "segmenter", "a3c", "dqn", "evaluate"]
    assert any(r.getMessage().startswith("stage monitor skipped: no camera input (monitor.input")
               for r in caplog.records)


def test_the_main_run_without_a_camera_input_shows_only_the_shifted_set(tiny_run):
    out, _, m = tiny_run
    assert "monitor" not in m["stages"] and not (out / "monitor").exists()
    assert not (out / "figures" / "fig19_monitor.png").exists()
    text = (out / "report.html").read_text()
    assert "figures/fig19_shifted.png" in text and "fig19_monitor" not in text and "monitor/" not in text


def test_a_camera_input_without_window_corners_fails_at_start_up(tmp_path, geometry):
    folder = _camera_folder(tmp_path, geometry, n=1)
    cfg = compose_cfg(["+experiment=wood", *TINY, f"monitor.input={folder}"], tmp_path / "cache")
    out = tmp_path / "out"
    with pytest.raises(ConfigError, match=r"monitor\.window_corners must be four \[x, y\] pixel positions .*got \[\]"):
        run(cfg, out_dir=out, base_dir=tmp_path)
    assert sorted(p.name for p in out.iterdir()) == ["config_resolved.yaml"]    # no stage started
    # alone, the monitor has no segmenter of its own: the checkpoint must be given
    alone = compose_cfg(["+experiment=monitor", f"monitor.input={folder}", CORNERS_ARG], tmp_path / "cache")
    with pytest.raises(ConfigError, match=r"monitor\.checkpoint must be the path of a checkpoint when the "
                                          r"monitor runs alone"):
        run(alone, out_dir=tmp_path / "alone", base_dir=tmp_path)


def test_the_run_own_segmenter_reads_the_camera_when_no_checkpoint_is_given(tmp_path, geometry):
    folder = _camera_folder(tmp_path, geometry)
    cfg = compose_cfg(["+experiment=wood", *TINY, "stages=[segmenter,monitor,report]", f"monitor.input={folder}",
                       CORNERS_ARG], tmp_path / "cache")
    out = tmp_path / "out"
    run(cfg, out_dir=out, base_dir=tmp_path)
    st = json.loads((out / "metrics.json").read_text())["stages"]
    assert list(st) == ["dataset", "segmenter", "monitor"]         # the records, the net, the camera
    own = out / "segmenter" / "best.pt"
    assert own.read_bytes() == pathlib.Path(st["segmenter"]["checkpoint"]).read_bytes()
    _assert_masks_are_the_checkpoints(folder, own, out / "monitor")
    assert st["monitor"]["image_size"] == [64, 32]              # the test scale's training images
    text = (out / "report.html").read_text()
    assert text.index("figures/fig19_shifted.png") < text.index("figures/fig19_monitor.png")
    assert "the run's own segmenter" in text and "href='segmenter/best.pt'" in text
