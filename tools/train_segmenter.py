#!/usr/bin/env python3
"""Build the synthetic segmentation datasets and train a segmenter on them (laptop or full scale).

Steps: a procedural sprite bank (Algorithm 1, cached as PNG), stand-in ballistic frames (until
the outcome store holds DEM frames), the train/test dataset and a shifted test set with unseen
sprites, backgrounds, blur and noise (Algorithm 2, cached as PNG + manifest), training (Table 1)
and a final evaluation of the best checkpoint on the test and shifted sets (Table 3). Writes
``summary.json`` beside the checkpoints and plots.

    python tools/train_segmenter.py --out outputs/vision/unet-laptop            # laptop scale, <= 5 min
    python tools/train_segmenter.py --scale full --model unet --out outputs/vision/unet-full   # GPU
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))

import torch  # noqa: E402

from afrlift._atomic import write_text_atomic  # noqa: E402
from afrlift.vision.ballistic_frames import SOURCE_VERSION, random_ballistic_frames  # noqa: E402
from afrlift.vision.sprite_bank import PROCEDURAL_GENERATOR_VERSION  # noqa: E402
from afrlift.vision.dataset import DatasetError, SegmentationDataset, build_dataset, load_manifest  # noqa: E402
from afrlift.vision.frame_style import StyleRanges  # noqa: E402
from afrlift.vision.segmenter import Segmenter  # noqa: E402
from afrlift.vision.sprite_bank import procedural_sprite_bank  # noqa: E402
from afrlift.vision.metrics import segmentation_scores  # noqa: E402
from afrlift.vision.dataset import load_arrays  # noqa: E402
from afrlift.vision.train import train  # noqa: E402
from afrlift.vision.train_config import TrainConfig  # noqa: E402

SCALES = {
    # laptop: two CPU cores, minutes. full: the article's Table 1 sizes, a GPU.
    # median_ksize: Table 1's 3 px median at 496 x 320 is ~1 px at 160 x 96: a 3 px median there
    # erases the 1-2 px specks and gaps the masks hold (median of the masks alone: dice 0.92)
    "laptop": {"width": 160, "height": 96, "n_frames": 600, "n_shifted": 150, "sprites": 300, "median_ksize": 0,
               "model_kwargs": {"unet": {"width": 8}, "transunet": {"widths": [8, 16, 32], "embed_dim": 64,
                                                                      "num_heads": 4, "mlp_dim": 128,
                                                                      "decoder_width": 64, "dropout": 0.0}},
               "epochs": 14, "lr": 2e-3, "batch_size": 8, "time_limit_s": 300.0, "threads": 2},
    "full": {"width": 496, "height": 320, "n_frames": 4200, "n_shifted": 820, "sprites": 500, "median_ksize": 3,
             "model_kwargs": {"unet": {"width": 64}, "transunet": {}},
             "epochs": None, "lr": None, "batch_size": 8, "time_limit_s": 0.0, "threads": 16},
}


def dataset(root: pathlib.Path, build) -> pathlib.Path:
    """Reuse a verified dataset at ``root`` or build it."""
    try:
        load_manifest(root)
        return root
    except DatasetError:
        if (root / "manifest.json").exists():
            raise
    build()
    return root


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scale", choices=tuple(SCALES), default="laptop")
    ap.add_argument("--model", choices=("unet", "transunet"), default="unet")
    ap.add_argument("--out", type=pathlib.Path, required=True, help="run folder (checkpoints, plots)")
    ap.add_argument("--data", type=pathlib.Path, default=pathlib.Path(".cache/vision"),
                    help="cache folder for sprite banks and datasets")
    ap.add_argument("--model-width", type=int, help="UNet width (overrides the scale's)")
    ap.add_argument("--epochs", type=int)
    ap.add_argument("--time-limit", type=float, help="seconds of training (0: none)")
    ap.add_argument("--threads", type=int)
    ap.add_argument("--lr", type=float)
    ap.add_argument("--median", type=int, help="median filter aperture [px] (overrides the scale's)")
    ap.add_argument("--amp", choices=("auto", "on", "off"), default="auto")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    sc = SCALES[args.scale]
    threads = args.threads or sc["threads"]
    torch.set_num_threads(threads)
    W, H = sc["width"], sc["height"]

    t0 = time.perf_counter()
    bank = procedural_sprite_bank(sc["sprites"], seed=args.seed, cache_dir=args.data)
    # unseen sprites for the shifted set: other procedural seeds, never used in training
    bank_shifted = procedural_sprite_bank(max(50, sc["sprites"] // 3), seed=args.seed + 1000, cache_dir=args.data)
    # the cache name changes with everything that changes the images
    tag = (f"{args.scale}-{W}x{H}-n{sc['n_frames']}-s{args.seed}"
           f"-f{SOURCE_VERSION}-g{PROCEDURAL_GENERATOR_VERSION}")
    main_root = dataset(args.data / f"data-{tag}", lambda: build_dataset(
        random_ballistic_frames(sc["n_frames"], seed=args.seed), args.data / f"data-{tag}", bank=bank,
        width=W, height=H, seed=args.seed, name=f"synthetic-{tag}", progress=not args.no_progress))
    shifted_root = dataset(args.data / f"shifted-{tag}", lambda: build_dataset(
        random_ballistic_frames(sc["n_shifted"], seed=args.seed + 1000), args.data / f"shifted-{tag}",
        bank=bank_shifted, width=W, height=H, seed=args.seed + 1000, style=StyleRanges.shifted(),
        test_fraction=1.0, name=f"shifted-{tag}", progress=not args.no_progress))
    data_seconds = time.perf_counter() - t0

    base = TrainConfig.article_unet() if args.model == "unet" else TrainConfig.article_transunet()
    kwargs = dict(sc["model_kwargs"][args.model])
    if args.model_width:
        kwargs["width" if args.model == "unet" else "widths"] = (
            args.model_width if args.model == "unet" else [args.model_width * 2 ** k for k in range(3)])
    changes = {"model_kwargs": kwargs, "num_threads": threads, "seed": args.seed, "amp": args.amp,
               "batch_size": sc["batch_size"], "progress": not args.no_progress,
               "time_limit_s": sc["time_limit_s"] if args.time_limit is None else args.time_limit}
    changes["median_ksize"] = sc["median_ksize"] if args.median is None else args.median
    if sc["epochs"] is not None:
        changes["epochs"] = sc["epochs"]
    if sc["lr"] is not None:
        changes["lr"] = sc["lr"]
    if args.epochs:
        changes["epochs"] = args.epochs
    if args.lr:
        changes["lr"] = args.lr
    cfg = base.replace(**changes)
    train_set = SegmentationDataset(main_root, "train", median_ksize=cfg.median_ksize)
    test_set = SegmentationDataset(main_root, "test", median_ksize=cfg.median_ksize)
    shifted_set = SegmentationDataset(shifted_root, "test", median_ksize=cfg.median_ksize)
    print(f"data: {len(train_set)} train, {len(test_set)} test, {len(shifted_set)} shifted at {W}x{H} "
          f"({data_seconds:.0f} s to build or verify)", flush=True)
    res = train(cfg, train_set, test_set, args.out, extra_sets={"shifted": shifted_set})

    # final scores of the best checkpoint through the public Segmenter (what the reward uses)
    seg = Segmenter.from_checkpoint(res.best_checkpoint, num_threads=threads)
    final = {}
    for name, root, split in (("test", main_root, "test"), ("shifted", shifted_root, "test")):
        imgs, masks = load_arrays(load_manifest(root, verify=False), split)
        final[name] = segmentation_scores(seg.predict(imgs), masks).to_dict()
    summary = {"scale": args.scale, "model": args.model, "resolution": [W, H], "threads": threads,
               "n_parameters": res.n_parameters, "best_epoch": res.best_epoch, "epochs_run": res.epochs_run,
               "stopped_because": res.stopped_because, "train_seconds": res.train_seconds, "amp": res.amp,
               "scores": final, "config": cfg.to_dict(), "data": {"main": str(main_root), "shifted": str(shifted_root)}}
    write_text_atomic(args.out / "summary.json", json.dumps(summary, indent=1))
    print(json.dumps({k: summary[k] for k in ("model", "n_parameters", "best_epoch", "epochs_run",
                                             "stopped_because", "train_seconds", "amp")}, indent=1))
    for name, s in final.items():
        print(f"{name:8s} dice {s['dice']:.4f}  IoU {s['iou']:.4f}  precision {s['precision']:.4f}  "
              f"(mean per-image dice {s['mean_dice']:.4f}, {s['n_images']} images)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
