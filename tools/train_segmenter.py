#!/usr/bin/env python3
"""Build the synthetic segmentation datasets and train a segmenter on them (laptop or full scale).

Steps: a procedural sprite bank (Algorithm 1, cached as PNG), stand-in ballistic frames (until
the outcome store holds DEM frames), the train/test dataset and a shifted test set with unseen
sprites, backgrounds, blur and noise (Algorithm 2, cached as PNG + manifest), training (Table 1)
and a final evaluation of the best checkpoint on the test and shifted sets (Table 3). Writes
``summary.json`` beside the checkpoints and plots.

    python tools/train_segmenter.py --out outputs/vision/unet-laptop --threads 1  # laptop scale, 5 CPU min
    python tools/train_segmenter.py --scale full --model unet --out outputs/vision/unet-full   # GPU
"""
from __future__ import annotations

import argparse
import dataclasses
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
    # laptop 320 x 208 px: 400 x 416 px/m over the 0.8 m x 0.5 m window, so the r = 5 mm
    # particles are 2 px in radius (at 160 x 96 they were 1 px and the dice stalled at 0.92).
    # median_ksize 0: a 3 px median of the masks alone scores dice 0.976 at 320 x 208
    # (0.969 at 256 x 160, 0.940 at 160 x 96): it would erase what the masks hold.
    # The 300 s budget counts CPU seconds per thread (time_clock "cpu"): the machine is shared.
    "laptop": {"width": 320, "height": 208, "n_frames": 1000, "n_shifted": 150, "sprites": 300, "median_ksize": 0,
               "backgrounds": ("steel", "dark_steel"),
               "model_kwargs": {"unet": {"width": 8}, "transunet": {"widths": [8, 16, 32], "embed_dim": 64,
                                                                      "num_heads": 4, "mlp_dim": 128,
                                                                      "decoder_width": 64, "dropout": 0.0}},
               "epochs": 30, "lr": 2e-3, "batch_size": 4, "time_limit_s": 300.0, "threads": 2,
               "lr_schedule": "cosine_time", "time_clock": "cpu"},
    "full": {"width": 496, "height": 320, "n_frames": 4200, "n_shifted": 820, "sprites": 500, "median_ksize": 3,
             "backgrounds": ("steel", "dark_steel"),
             "model_kwargs": {"unet": {"width": 64}, "transunet": {}},
             "epochs": None, "lr": None, "batch_size": 8, "time_limit_s": 0.0, "threads": 16,
             "lr_schedule": "cosine", "time_clock": "wall"},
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
    ap.add_argument("--time-clock", choices=("wall", "cpu"), help="what --time-limit counts (default: the scale's)")
    ap.add_argument("--lr", type=float)
    ap.add_argument("--lr-schedule", choices=("cosine", "step", "plateau", "constant", "cosine_time"))
    ap.add_argument("--median", type=int, help="median filter aperture [px] (overrides the scale's)")
    ap.add_argument("--amp", choices=("auto", "on", "off"), default="auto")
    ap.add_argument("--resolution", help="W x H of the images (overrides the scale's), e.g. 256x160")
    ap.add_argument("--frames", type=int, help="frames of the train/test dataset (overrides the scale's)")
    ap.add_argument("--batch-size", type=int)
    ap.add_argument("--train-backgrounds", help="casing families of the train/test frames, comma-separated "
                    "(default: the scale's; the shifted set always uses painted,rusty)")
    ap.add_argument("--no-shifted-history", action="store_true",
                    help="score the shifted set only at the end, not after every epoch (saves its time)")
    ap.add_argument("--data-only", action="store_true", help="build (or verify) the datasets and stop")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    sc = SCALES[args.scale]
    threads = args.threads or sc["threads"]
    torch.set_num_threads(threads)
    W, H = sc["width"], sc["height"]
    if args.resolution:
        W, H = (int(v) for v in args.resolution.lower().split("x"))
    n_frames = args.frames or sc["n_frames"]
    families = tuple((args.train_backgrounds or ",".join(sc["backgrounds"])).split(","))
    style = dataclasses.replace(StyleRanges.training(), backgrounds=families)

    t0 = time.perf_counter()
    bank = procedural_sprite_bank(sc["sprites"], seed=args.seed, cache_dir=args.data)
    # unseen sprites for the shifted set: other procedural seeds, never used in training
    bank_shifted = procedural_sprite_bank(max(50, sc["sprites"] // 3), seed=args.seed + 1000, cache_dir=args.data)
    # the cache name changes with everything that changes the images
    tag = (f"{args.scale}-{W}x{H}-n{n_frames}-s{args.seed}"
           f"-f{SOURCE_VERSION}-g{PROCEDURAL_GENERATOR_VERSION}")
    shifted_tag = tag                  # the shifted set does not depend on the training families
    if families != StyleRanges.training().backgrounds:
        tag += "-bg" + "+".join(families)
    main_root = dataset(args.data / f"data-{tag}", lambda: build_dataset(
        random_ballistic_frames(n_frames, seed=args.seed), args.data / f"data-{tag}", bank=bank,
        width=W, height=H, seed=args.seed, style=style, name=f"synthetic-{tag}", progress=not args.no_progress))
    shifted_root = dataset(args.data / f"shifted-{shifted_tag}", lambda: build_dataset(
        random_ballistic_frames(sc["n_shifted"], seed=args.seed + 1000), args.data / f"shifted-{shifted_tag}",
        bank=bank_shifted, width=W, height=H, seed=args.seed + 1000, style=StyleRanges.shifted(),
        test_fraction=1.0, name=f"shifted-{shifted_tag}", progress=not args.no_progress))
    data_seconds = time.perf_counter() - t0
    if args.data_only:
        print(f"data: {main_root}, {shifted_root} ({data_seconds:.0f} s to build or verify)")
        return 0

    base = TrainConfig.article_unet() if args.model == "unet" else TrainConfig.article_transunet()
    kwargs = dict(sc["model_kwargs"][args.model])
    if args.model_width:
        kwargs["width" if args.model == "unet" else "widths"] = (
            args.model_width if args.model == "unet" else [args.model_width * 2 ** k for k in range(3)])
    changes = {"model_kwargs": kwargs, "num_threads": threads, "seed": args.seed, "amp": args.amp,
               "batch_size": args.batch_size or sc["batch_size"], "progress": not args.no_progress,
               "time_limit_s": sc["time_limit_s"] if args.time_limit is None else args.time_limit}
    changes["median_ksize"] = sc["median_ksize"] if args.median is None else args.median
    changes["time_clock"] = args.time_clock or sc["time_clock"]
    changes["lr_schedule"] = args.lr_schedule or sc["lr_schedule"]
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
    res = train(cfg, train_set, test_set, args.out,
                extra_sets=None if args.no_shifted_history else {"shifted": shifted_set})

    # final scores of the best checkpoint through the public Segmenter (what the reward uses)
    seg = Segmenter.from_checkpoint(res.best_checkpoint, num_threads=threads)
    final = {}
    for name, root, split in (("test", main_root, "test"), ("shifted", shifted_root, "test")):
        imgs, masks = load_arrays(load_manifest(root, verify=False), split)
        final[name] = segmentation_scores(seg.predict(imgs), masks).to_dict()
    summary = {"scale": args.scale, "model": args.model, "resolution": [W, H], "threads": threads,
               "n_parameters": res.n_parameters, "best_epoch": res.best_epoch, "epochs_run": res.epochs_run,
               "stopped_because": res.stopped_because, "train_seconds": res.train_seconds,
               "train_cpu_seconds": res.train_cpu_seconds, "amp": res.amp,
               "scores": final, "config": cfg.to_dict(), "data": {"main": str(main_root), "shifted": str(shifted_root)}}
    write_text_atomic(args.out / "summary.json", json.dumps(summary, indent=1))
    print(json.dumps({k: summary[k] for k in ("model", "n_parameters", "best_epoch", "epochs_run",
                                             "stopped_because", "train_seconds", "train_cpu_seconds", "amp")}, indent=1))
    for name, s in final.items():
        print(f"{name:8s} dice {s['dice']:.4f}  IoU {s['iou']:.4f}  precision {s['precision']:.4f}  "
              f"(mean per-image dice {s['mean_dice']:.4f}, {s['n_images']} images)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
