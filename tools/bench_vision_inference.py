#!/usr/bin/env python3
"""Inference time of the Segmenter per frame on the CPU (prints; asserts nothing).

Times ``Segmenter.predict`` (median filter + [0, 1] scaling + network + threshold) on uint8
frames at the given resolution, one frame per call and in batches, with ``--threads`` torch
threads (the laptop target: <= 30 ms per frame on one core at 160 x 96).

    python tools/bench_vision_inference.py --checkpoint outputs/vision/unet-laptop/best.pt --threads 1
    python tools/bench_vision_inference.py --width 8 --resolution 160x96     # untrained net
"""
from __future__ import annotations

import argparse
import os
import pathlib
import platform
import statistics
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from afrlift.vision import Segmenter, models  # noqa: E402


def time_calls(fn, n: int) -> list[float]:
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", type=pathlib.Path, help="a training checkpoint (best.pt)")
    ap.add_argument("--model", choices=("unet", "transunet"), default="unet", help="without --checkpoint")
    ap.add_argument("--width", type=int, default=8, help="UNet width without --checkpoint")
    ap.add_argument("--resolution", default="160x96", help="W x H of the frames")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--frames", type=int, default=50, help="timed single-frame calls")
    ap.add_argument("--batch", type=int, default=16)
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    W, H = (int(v) for v in args.resolution.lower().split("x"))
    if args.checkpoint:
        seg = Segmenter.from_checkpoint(args.checkpoint, batch_size=args.batch)
        what = str(args.checkpoint)
    else:
        torch.manual_seed(0)
        net = models.UNet(width=args.width) if args.model == "unet" else models.TransUNet(
            widths=(8, 16, 32), embed_dim=64, num_heads=4, mlp_dim=128, decoder_width=64, img_size=(H, W))
        seg = Segmenter(net, batch_size=args.batch)
        what = f"untrained {args.model} (width {args.width})"
    n_params = models.count_parameters(seg.model)
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 256, (max(args.frames, args.batch), H, W, 3), dtype=np.uint8)
    seg.predict(frames[:2])  # warm-up (allocations, kernel choice)
    single = time_calls(lambda it=iter(frames): seg.predict(next(it)), args.frames)
    batched = time_calls(lambda: seg.predict(frames[:args.batch]), 5)
    print(f"model        {what}, {n_params:,} parameters")
    print(f"machine      {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs visible, "
          f"torch {torch.__version__}, {torch.get_num_threads()} thread(s)")
    print(f"frames       {W} x {H} uint8 RGB")
    print(f"one by one   median {1e3 * statistics.median(single):.1f} ms/frame "
          f"(min {1e3 * min(single):.1f}, max {1e3 * max(single):.1f}, {len(single)} calls)")
    print(f"batch of {args.batch:<3d} median {1e3 * statistics.median(batched) / args.batch:.1f} ms/frame")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
