#!/usr/bin/env python3
"""How well a segmenter transfers: dice on the test and shifted sets, the reward from its masks
against the ground truth's frame by frame, dice under single camera changes, and the per-frame
costs on one core (segmenter and the exact DBSCAN reward path).

The dataset folder is the orchestrator's (``<cache>/vision/datasets/<key>`` with ``train/``,
``test/``, ``shifted/``); the window comes from a record of the outcome store (``--store``) or
the default scene. Eq. (1) is applied per frame without the mass check (a camera has no masses),
so every frame's branch is decided by its masks. Writes JSON to ``--out`` and prints a summary.

    PYTHONPATH=python python tools/vision_transfer.py --checkpoint <segmenter dir>/best.pt \\
        --data <cache>/vision/datasets/<key> --store <cache>/outcomes --out transfer.json

``--mask-pool`` is the reward's ``mask_pool`` (the laptop scale's 2: Eq. (1) on the 320 x 608
masks reduced to 160 x 304).
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))

import numpy as np  # noqa: E402

from afrlift.monitor import frame_agreement  # noqa: E402
from afrlift.reward import RewardConfig, frame_reward, regions_for_mask  # noqa: E402
from afrlift.vision import FrameStyle, Segmenter, segmentation_scores  # noqa: E402
from afrlift.vision.camera_effects import camera_pose, glare_band, lighting, sensor  # noqa: E402
from afrlift.vision.dataset import load_arrays, load_manifest  # noqa: E402

NEUTRAL = FrameStyle(background="steel", background_seed=0, gain=1.0, tint=(1.0, 1.0, 1.0),
                     light_gradient=0.0, light_angle=0.0, exposure_s=0.0, defocus_px=0.0,
                     noise_sigma=0.0, jpeg_quality=0)


def _style(**kw) -> FrameStyle:
    return FrameStyle(**{**NEUTRAL.__dict__, **kw})


# one camera change at a time, applied to the clean test frames (already rendered, so these
# come on top of the test set's own look)
CHANGES = {
    "white balance (R x1.15, B x0.85)": lambda im, m, rng: (lighting(im, _style(tint=(1.15, 1.0, 0.85))), m),
    "gamma 1.6": lambda im, m, rng: (sensor(im, _style(gamma=1.6), rng).astype(np.float32), m),
    "gamma 0.6": lambda im, m, rng: (sensor(im, _style(gamma=0.6), rng).astype(np.float32), m),
    "defocus sigma 1.0 px": lambda im, m, rng: (sensor(im, _style(defocus_px=1.0), rng).astype(np.float32), m),
    "JPEG quality 40": lambda im, m, rng: (sensor(im, _style(jpeg_quality=40), rng).astype(np.float32), m),
    "vignetting 0.5": lambda im, m, rng: (lighting(im, _style(vignette=0.5)), m),
    "reflection band 0.5": lambda im, m, rng: (glare_band(im, 0.5, rng), m),
    "rotation 4 deg": lambda im, m, rng: camera_pose(im, m, 4.0, 1.0),
    "noise sigma 10": lambda im, m, rng: (sensor(im, _style(noise_sigma=10.0), rng).astype(np.float32), m),
}


def _geometry(store: pathlib.Path | None):
    if store is not None:
        from afrlift.elevator.record import RunRecord
        recs = sorted((store / "records").glob("*.npz"))
        if recs:
            return RunRecord.load(recs[0]).window
    from afrlift.elevator import SceneConfig
    from afrlift.elevator.geometry import window_geometry
    return window_geometry(SceneConfig())


def _ms_per_call(fn, items, repeats: int = 3) -> float:
    best = []
    for _ in range(repeats):
        c0 = time.process_time()
        for it in items:
            fn(it)
        best.append((time.process_time() - c0) / len(items))
    return 1e3 * float(np.median(best))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", type=pathlib.Path, required=True)
    ap.add_argument("--data", type=pathlib.Path, required=True, help="dataset folder with test/ and shifted/")
    ap.add_argument("--store", type=pathlib.Path, help="outcome store (for the window geometry)")
    ap.add_argument("--speed", type=float, default=1.0, help="belt speed for Eq. (1)'s speed term [m/s]")
    ap.add_argument("--mask-pool", type=int, default=1, help="the reward's mask_pool (laptop scale: 2)")
    ap.add_argument("--timing-frames", type=int, default=30)
    ap.add_argument("--out", type=pathlib.Path)
    args = ap.parse_args(argv)
    import torch
    torch.set_num_threads(1)
    seg = Segmenter.from_checkpoint(args.checkpoint, num_threads=1)
    geo = _geometry(args.store)
    cfg = RewardConfig(mask_pool=args.mask_pool)
    result: dict = {"checkpoint": str(args.checkpoint), "data": str(args.data)}
    test_x = test_y = None
    for name in ("test", "shifted"):
        x, y = load_arrays(load_manifest(args.data / name), "test")
        pred = seg.predict(x)
        regions = regions_for_mask(geo, y.shape[1:])
        result[name] = {"n": len(x), **segmentation_scores(pred, y).to_dict(),
                        "reward": frame_agreement(list(pred), list(y), regions, args.speed, cfg).to_dict()}
        if name == "test":
            test_x, test_y = x, y
    changes = {}
    for label, fn in CHANGES.items():
        rng = np.random.default_rng(0)
        xs, ys = [], []
        for im, m in zip(test_x, test_y):
            a, b = fn(im.astype(np.float32), m, rng)
            xs.append(np.clip(np.round(a), 0, 255).astype(np.uint8))
            ys.append(b)
        changes[label] = segmentation_scores(seg.predict(np.stack(xs)), np.stack(ys)).dice
    result["camera_changes_dice"] = changes
    frames = list(test_x[:args.timing_frames])
    result["segmenter_cpu_ms_per_frame_1_core"] = _ms_per_call(lambda f: seg.predict(f), frames)
    regions = regions_for_mask(geo, test_y.shape[1:])
    masks = list(seg.predict(test_x[:args.timing_frames]))
    result["reward_cpu_ms_per_frame_1_core"] = _ms_per_call(
        lambda m: frame_reward(m, regions_for_mask(geo, m.shape), args.speed, 0.0, 0.0, cfg), masks)
    text = json.dumps(result, indent=1)
    if args.out:
        args.out.write_text(text)
    for name in ("test", "shifted"):
        r = result[name]
        print(f"{name:8s} n={r['n']:4d} dice {r['dice']:.4f} IoU {r['iou']:.4f} precision {r['precision']:.4f} "
              f"recall {r['recall']:.4f} | reward: same branch {r['reward']['same_branch']:.3f}, "
              f"mean |dR| {r['reward']['mean_abs_reward_diff']:.4f}, max {r['reward']['max_abs_reward_diff']:.3f}")
    for label, d in changes.items():
        print(f"  test + {label:36s} dice {d:.4f}")
    print(f"segmenter {result['segmenter_cpu_ms_per_frame_1_core']:.1f} CPU ms/frame, reward "
          f"{result['reward_cpu_ms_per_frame_1_core']:.1f} CPU ms/frame (1 core)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
