#!/usr/bin/env python3
"""Inference time of the Segmenter per frame on the CPU (prints; asserts nothing).

Times ``Segmenter.predict`` (median filter + [0, 1] scaling + network + threshold) on uint8
frames at the given resolution (default: the checkpoint's training size), one frame per call
and in batches, with ``--threads`` torch threads (the laptop target: <= 30 ms per frame on one
core at the laptop resolution). ``--repeats`` repeats the whole timing and reports the median
of the medians (the machine is shared: single timings are noisy). Wall time and the process's
CPU time are both printed: on a loaded machine the wall time also counts the time other jobs
held the core.

    python tools/bench_vision_inference.py --checkpoint outputs/vision/unet-laptop/best.pt --threads 1
    python tools/bench_vision_inference.py --width 8 --resolution 160x304     # untrained net, laptop size
    python tools/bench_vision_inference.py --checkpoint ... --no-fuse --amp off  # as before folding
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


def time_calls(fn, n: int) -> tuple[list[float], list[float]]:
    """Wall seconds and CPU seconds of this process (all threads) of each of n calls."""
    wall, cpu = [], []
    for _ in range(n):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return wall, cpu


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", type=pathlib.Path, help="a training checkpoint (best.pt)")
    ap.add_argument("--model", choices=("unet", "transunet"), default="unet", help="without --checkpoint")
    ap.add_argument("--width", type=int, default=8, help="UNet width without --checkpoint")
    ap.add_argument("--widths", help="UNet channels per level without --checkpoint, e.g. 8,16,32,64")
    ap.add_argument("--patch-size", type=int, default=1,
                    help="UNet patchify stem without --checkpoint (2: the blocks run at half resolution)")
    ap.add_argument("--resolution", help="W x H of the frames (default: the checkpoint's, else the laptop scale's 160x304)")
    ap.add_argument("--amp", choices=("auto", "off", "bf16"), default="auto",
                    help="Segmenter autocast (auto: as the checkpoint was trained; off without one)")
    ap.add_argument("--no-fuse", action="store_true", help="do not fold batch norm into the convolutions")
    ap.add_argument("--repeats", type=int, default=3, help="repeats of the whole timing")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--frames", type=int, default=50, help="timed single-frame calls")
    ap.add_argument("--batch", type=int, default=16)
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    opts = {"fuse": not args.no_fuse, "amp": args.amp}
    res = args.resolution
    if args.checkpoint:
        seg = Segmenter.from_checkpoint(args.checkpoint, batch_size=args.batch, **opts)
        what = str(args.checkpoint)
        if res is None:
            state = torch.load(args.checkpoint, map_location="cpu", weights_only=True)
            if "image_size" in state:
                res = f"{state['image_size'][1]}x{state['image_size'][0]}"
    W, H = (int(v) for v in (res or "160x304").lower().split("x"))
    if not args.checkpoint:
        opts["amp"] = "off" if args.amp == "auto" else args.amp
        torch.manual_seed(0)
        unet_kw = {"widths": [int(c) for c in args.widths.split(",")]} if args.widths else {"width": args.width}
        unet_kw["patch_size"] = args.patch_size
        net = models.UNet(**unet_kw) if args.model == "unet" else models.TransUNet(
            widths=(8, 16, 32), embed_dim=64, num_heads=4, mlp_dim=128, decoder_width=64, img_size=(H, W))
        seg = Segmenter(net, batch_size=args.batch, **opts)
        what = f"untrained {args.model} ({unet_kw if args.model == 'unet' else 'laptop size'})"
    n_params = models.count_parameters(seg.model)
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 256, (max(args.frames, args.batch), H, W, 3), dtype=np.uint8)
    seg.predict(frames[:2])  # warm-up (allocations, kernel choice)
    singles, singles_cpu, batches, batches_cpu, single = [], [], [], [], []
    for _ in range(args.repeats):
        single, single_cpu = time_calls(lambda it=iter(frames): seg.predict(next(it)), args.frames)
        singles.append(statistics.median(single))
        singles_cpu.append(statistics.median(single_cpu))
        bw, bc = time_calls(lambda: seg.predict(frames[:args.batch]), 5)
        batches.append(statistics.median(bw))
        batches_cpu.append(statistics.median(bc))
    print(f"model        {what}, {n_params:,} parameters")
    print(f"machine      {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs visible, "
          f"torch {torch.__version__}, {torch.get_num_threads()} thread(s)")
    print(f"frames       {W} x {H} uint8 RGB; batch norm folded: {opts['fuse']}, autocast: {seg.amp}")
    print(f"one by one   median {1e3 * statistics.median(singles):.1f} ms/frame over {args.repeats} repeats "
          f"of {args.frames} calls (repeat medians {', '.join(f'{1e3 * t:.1f}' for t in singles)}; "
          f"last repeat min {1e3 * min(single):.1f}, max {1e3 * max(single):.1f})")
    print(f"batch of {args.batch:<3d} median {1e3 * statistics.median(batches) / args.batch:.1f} ms/frame")
    # CPU time of the process: the work done, without the time the shared machine's other jobs
    # kept this thread waiting (with --threads 1: the time on one core of its own)
    print(f"CPU time     one by one median {1e3 * statistics.median(singles_cpu):.1f} ms/frame "
          f"(repeat medians {', '.join(f'{1e3 * t:.1f}' for t in singles_cpu)}); batch of {args.batch} "
          f"{1e3 * statistics.median(batches_cpu) / args.batch:.1f} ms/frame; "
          f"per thread: divide by {torch.get_num_threads()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
