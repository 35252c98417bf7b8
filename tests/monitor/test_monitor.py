"""The monitor: homography from four corners, any OpenCV source, masks against the warped
ground truth, the reward's terms per frame, and the files it writes."""
from __future__ import annotations

import csv
import pathlib

import cv2
import numpy as np
import pytest
import torch

from afrlift.elevator.frames import WindowFrame, WindowGeometry
from afrlift.monitor import MonitorConfig, WindowHomography, frame_agreement, frame_source, run_monitor
from afrlift.reward import regions_for_mask
from afrlift.vision import Compositor, FrameStyle, SpriteBank, WindowCamera
from afrlift.vision.checkpoint import save_checkpoint
from afrlift.vision.models import build_model
from afrlift.vision.sprites import Sprite

torch.set_num_threads(1)  # the test machine's cores are shared

W, H = 200, 125                      # the window image: 0.8 m x 0.5 m at 250 px/m
CAM = (480, 360)                     # the camera image (width, height)
CORNERS = ((70.0, 40.0), (430.0, 62.0), (405.0, 318.0), (95.0, 300.0))   # TL, TR, BR, BL
PLAIN = FrameStyle(background="steel", background_seed=0, gain=1.0, tint=(1.0, 1.0, 1.0),
                   light_gradient=0.0, light_angle=0.0, exposure_s=0.0, defocus_px=0.0,
                   noise_sigma=0.0, jpeg_quality=0)


@pytest.fixture()
def geometry() -> WindowGeometry:
    return WindowGeometry(x_min=0.0, x_max=0.8, z_min=0.0, z_max=0.5, lip_x=0.5, lip_z=0.2,
                          reward_window=(0.1, 0.8, 0.0, 0.5), fallback_region=(0.1, 0.5, 0.0, 0.25))


def _red_disc(radius: int = 20) -> Sprite:
    size = 2 * radius + 5
    yy, xx = np.mgrid[0:size, 0:size]
    inside = (yy - size // 2) ** 2 + (xx - size // 2) ** 2 <= radius ** 2
    rgba = np.zeros((size, size, 4), np.uint8)
    rgba[inside] = (230, 20, 20, 255)
    return Sprite(rgba=rgba, mask=inside)


def _frames(n: int) -> list[WindowFrame]:
    """Frames of a stream of 8-20 mm particles falling across the window."""
    rng = np.random.default_rng(3)
    out = []
    for k in range(n):
        m = 25
        u = 0.15 + 0.5 * rng.random(m) + 0.02 * k
        w = 0.05 + 0.4 * rng.random(m)
        out.append(WindowFrame(u=u, w=w, depth=rng.random(m), radius=rng.uniform(0.008, 0.02, m),
                               vu=np.zeros(m), vw=np.zeros(m), material="wood", bucket=0, phase=0.1 * k,
                               time=0.0))
    return out


def _window_to_camera(img: np.ndarray, hom: WindowHomography, cam_size) -> np.ndarray:
    """The known perspective warp: the window image as the camera sees it (inverse of
    rectify, pixel centres to pixel centres)."""
    inv = np.linalg.inv(hom.matrix.astype(np.float64))
    shift = np.array([[1, 0, 0.5], [0, 1, 0.5], [0, 0, 1]], np.float64)
    back = np.array([[1, 0, -0.5], [0, 1, -0.5], [0, 0, 1]], np.float64) @ inv @ shift
    return cv2.warpPerspective(img, back, cam_size, flags=cv2.INTER_LINEAR, borderValue=(40, 40, 40))


class RedSegmenter:
    """Material = red pixels (the discs are red, the background grey): a segmenter whose only
    error can come from the monitor's geometry and resampling."""

    def predict(self, frames: np.ndarray) -> np.ndarray:
        f = frames.astype(int)
        return (f[..., 0] - f[..., 1]) > 90


def _render(geometry, n):
    comp = Compositor(WindowCamera(geometry, W, H), SpriteBank({"wood": [_red_disc()]}))
    bg = np.full((H, W, 3), 110.0, np.float32)
    return [comp.render(f, PLAIN, np.random.default_rng(k), background=bg) for k, f in enumerate(_frames(n))]


def _dice(a, b) -> float:
    return 2 * np.logical_and(a, b).sum() / (a.sum() + b.sum())


def test_rectify_undoes_a_known_perspective_warp():
    hom = WindowHomography(CORNERS, W, H)
    yy, xx = np.mgrid[0:H, 0:W]
    img = np.stack([128 + 100 * np.sin(xx / 9.0), 128 + 100 * np.cos(yy / 7.0),
                    128 + 60 * np.sin((xx + yy) / 13.0)], -1).astype(np.uint8)
    back = hom.rectify(_window_to_camera(img, hom, CAM)).astype(float)
    inner = (slice(3, H - 3), slice(3, W - 3))
    assert np.abs(back[inner] - img[inner]).mean() < 3.0
    # the window corners map to the image corners, and back
    np.testing.assert_allclose(hom.to_window(np.array(CORNERS)), [[0, 0], [W, 0], [W, H], [0, H]], atol=1e-6)
    np.testing.assert_allclose(hom.to_camera(hom.to_window(np.array(CORNERS))), CORNERS, atol=1e-6)


def test_a_camera_much_finer_than_the_window_image_is_shrunk_before_warping():
    big = tuple((4 * x, 4 * y) for x, y in CORNERS)
    assert WindowHomography(big, W, H).shrink_factor() >= 3
    assert WindowHomography(CORNERS, W, H).shrink_factor() == 1


@pytest.mark.parametrize("corners, why", [
    (((70, 40), (430, 62), (95, 300), (405, 318)), "crossed"),
    (((70, 40), (95, 300), (405, 318), (430, 62)), "counter-clockwise"),
    (((0, 0), (1, 0), (1, 1), (0, 1)), "too small")])
def test_corners_in_another_order_or_degenerate_are_rejected(corners, why):
    with pytest.raises(ValueError, match=r"monitor.window_corners must be a convex quadrilateral"):
        WindowHomography(corners, W, H)


def test_monitor_masks_of_a_perspective_video_match_the_warped_ground_truth(tmp_path, geometry):
    """The project's own frames (Algorithm 2) seen through a known perspective warp, written as
    a video: the monitor's masks, in the window image, are the frames' ground truth."""
    rendered = _render(geometry, 8)
    hom = WindowHomography(CORNERS, W, H)
    video = tmp_path / "camera.avi"
    wr = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 5.0, CAM)
    for img, _ in rendered:
        wr.write(cv2.cvtColor(_window_to_camera(img, hom, CAM), cv2.COLOR_RGB2BGR))
    wr.release()
    cfg = MonitorConfig(input=str(video), checkpoint="unused.pt", window_corners=CORNERS, geometry=geometry,
                        width=W, height=H, belt_speed=1.2, batch_size=3, samples=2)
    res = run_monitor(cfg, tmp_path / "out", segmenter=RedSegmenter())
    assert res.n_frames == 8 and res.fps == pytest.approx(5.0)
    masks = [cv2.imread(str(tmp_path / "out" / "masks" / f"{k:05d}.png"), cv2.IMREAD_GRAYSCALE) > 127
             for k in range(8)]
    truth = [m for _, m in rendered]
    dice = [_dice(a, b) for a, b in zip(masks, truth)]
    assert min(dice) > 0.9, dice
    # the same frames one pixel off would score far lower: the geometry, not the tolerance, passes
    assert max(_dice(np.roll(t, 2, axis=1), t) for t in truth) < min(dice) - 0.05
    # the CSV holds the reward's terms of exactly those masks
    regions = regions_for_mask(geometry, (H, W))
    rows = list(csv.DictReader(open(res.terms_csv)))
    assert [int(r["frame"]) for r in rows] == list(range(8))
    from afrlift.monitor import frame_terms
    for r, t in zip(rows, frame_terms(masks, regions, 1.2, cfg.reward)):
        assert int(r["window_px"]) == t.window_px and int(r["red_px"]) == t.red_px
        assert r["branch"] == t.branch and float(r["reward"]) == pytest.approx(t.reward, abs=1e-5)
    assert float(rows[3]["time_s"]) == pytest.approx(3 / 5.0)
    # and the reward from the monitor's masks is the ground truth's
    agree = frame_agreement(masks, truth, regions, 1.2)
    assert agree.same_branch == 1.0 and agree.mean_abs_reward_diff < 0.01
    # every output exists and the overlay video has every frame
    for p in (res.overlay_video, res.plot, res.report, res.summary, res.figure, *res.samples):
        assert pathlib.Path(p).is_file(), p
    cap = cv2.VideoCapture(str(res.overlay_video))
    n = 0
    while cap.read()[0]:
        n += 1
    assert n == 8 and len(res.samples) == 2
    assert not list((tmp_path / "out").glob(".*tmp*"))


def test_a_folder_of_images_is_read_in_name_order_and_a_checkpoint_runs(tmp_path, geometry):
    rendered = _render(geometry, 3)
    hom = WindowHomography(CORNERS, W, H)
    folder = tmp_path / "frames"
    folder.mkdir()
    for k, (img, _) in enumerate(rendered):
        cv2.imwrite(str(folder / f"f{k:03d}.png"), cv2.cvtColor(_window_to_camera(img, hom, CAM), cv2.COLOR_RGB2BGR))
    (folder / "notes.txt").write_text("not an image")
    got = [i for i, _ in frame_source(str(folder))]
    assert got == [0, 1, 2]
    assert [i for i, _ in frame_source(str(folder), step=2)] == [0, 2]
    # a real (untrained) segmenter checkpoint: the image size comes from it
    torch.manual_seed(0)
    model = build_model("unet", widths=[4, 4, 8, 8])
    ckpt = tmp_path / "best.pt"
    save_checkpoint(ckpt, {"model_name": "unet", "model_config": model.config, "model_state": model.state_dict(),
                           "preprocess": {"median_ksize": 0}, "threshold": 0.5, "image_size": [H, W], "amp": {}})
    res = run_monitor(MonitorConfig(input=str(folder), checkpoint=str(ckpt), window_corners=CORNERS,
                                    geometry=geometry, codec="MJPG", write_masks=False),
                      tmp_path / "out")
    assert res.n_frames == 3 and res.image_size == (H, W) and res.masks_dir is None
    assert res.overlay_video.suffix == ".avi" and res.overlay_video.is_file()
    assert len(list(csv.DictReader(open(res.terms_csv)))) == 3


def test_bad_monitor_inputs_name_the_key(tmp_path, geometry):
    ok = dict(input=str(tmp_path), checkpoint="x.pt", window_corners=CORNERS, geometry=geometry)
    with pytest.raises(ValueError, match=r"monitor.window_corners must be four \[x, y\]"):
        MonitorConfig(**{**ok, "window_corners": ((0, 0), (1, 0), (1, 1))})
    with pytest.raises(ValueError, match=r"monitor.belt_speed must be a speed in \[0.5, 2.0\] m/s, got 3.0"):
        MonitorConfig(**{**ok, "belt_speed": 3.0})
    with pytest.raises(ValueError, match=r"monitor.codec must be one of"):
        MonitorConfig(**{**ok, "codec": "H264"})
    with pytest.raises(ValueError, match=r"monitor.width and monitor.height must be given together"):
        MonitorConfig(**{**ok, "width": 64})
    with pytest.raises(ValueError, match=r"monitor.input .*missing.mp4' does not exist"):
        list(frame_source(str(tmp_path / "missing.mp4")))
    with pytest.raises(ValueError, match=r"is a folder without images"):
        list(frame_source(str(tmp_path)))


def test_frame_agreement_counts_branch_flips(geometry):
    regions = regions_for_mask(geometry, (H, W))
    outside = np.zeros((H, W), bool)
    outside[10:30, 160:190] = True               # right of the red region: shaped branch
    red = np.zeros((H, W), bool)
    red[80:110, 40:70] = True                     # inside the red region: penalty branch
    same = frame_agreement([outside, red], [outside, red], regions)
    assert same.same_branch == 1.0 and same.max_abs_reward_diff == 0.0
    flipped = frame_agreement([outside, red], [outside, outside], regions)
    assert flipped.same_branch == 0.5 and flipped.max_abs_reward_diff > 1.0
