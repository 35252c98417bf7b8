#!/usr/bin/env python3
"""Training throughput of the UNET on the CPU: optimizer steps and crops per second (prints;
asserts nothing).

Times :func:`afrlift.vision.train_loop.train_epoch` (crops, flips, forward, loss, backward,
Adam) on random uint8 frames, for each setting of torch threads, data-parallel shares and batch
size given, in alternation (``--repeats`` rounds, median reported; the machine may be shared).

    python tools/bench_vision_training.py                               # the laptop network
    python tools/bench_vision_training.py --settings 2:1:8 1:1:8 2:2:16  # threads:shares:batch
"""
from __future__ import annotations

import argparse
import pathlib
import platform
import statistics
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))

import torch  # noqa: E402

from afrlift.vision.train import _new_state  # noqa: E402
from afrlift.vision.train_config import TrainConfig  # noqa: E402
from afrlift.vision.train_loop import train_epoch  # noqa: E402


def setting(text: str) -> tuple[int, int, int]:
    try:
        threads, shares, batch = (int(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"setting {text!r}: expected threads:shares:batch, e.g. 2:2:16")
    return threads, shares, batch


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--widths", default="8,8,16,32")
    ap.add_argument("--patch-size", type=int, default=2)
    ap.add_argument("--light-channels", default="brightness,contrast", help="comma separated, '' for none")
    ap.add_argument("--resolution", default="320x608", help="W x H of the frames the crops come from")
    ap.add_argument("--crop", default="128x224", help="H x W of the training crops")
    ap.add_argument("--settings", nargs="+", type=setting, default=[(2, 1, 8), (1, 1, 8), (2, 2, 16)],
                    help="threads:shares:batch, each timed in turn")
    ap.add_argument("--steps", type=int, default=40, help="timed optimizer steps per setting and round")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    w, h = (int(v) for v in args.resolution.lower().split("x"))
    ch, cw = (int(v) for v in args.crop.lower().split("x"))
    kinds = [k for k in args.light_channels.split(",") if k]
    model_kwargs = {"widths": [int(c) for c in args.widths.split(",")], "patch_size": args.patch_size,
                    "light_channels": kinds}
    gen = torch.Generator().manual_seed(0)
    x = (torch.rand(64, 3, h, w, generator=gen) * 255).to(torch.uint8)
    y = (torch.rand(64, 1, h, w, generator=gen) > 0.9).to(torch.uint8)
    print(f"machine      {platform.machine()}, {torch.get_num_threads()} torch threads by default, torch {torch.__version__}")
    print(f"network      UNET {model_kwargs}, crops {ch} x {cw} of {w} x {h} frames")
    times: dict[tuple, list[float]] = {s: [] for s in args.settings}
    for _ in range(args.repeats):
        for s in args.settings:
            threads, shares, batch = s
            cfg = TrainConfig(model="unet", model_kwargs=model_kwargs, epochs=1, steps=args.steps + 3,
                              batch_size=batch, crop_size=(ch, cw), crops_per_image=64, dice_weight=1.0,
                              num_threads=threads, data_parallel=shares, lr_schedule="cosine_steps",
                              amp="off", progress=False)
            torch.set_num_threads(threads // shares)

            class Sets:
                x_train = x
            state = _new_state(cfg, Sets, torch.device("cpu"))
            warm = cfg.replace(steps=3)
            train_epoch(state, x, y, warm, 1, device=torch.device("cpu"), amp_dtype=None, spent=0.0,
                        t0=time.perf_counter(), c0=time.process_time())
            t0 = time.perf_counter()
            train_epoch(state, x, y, cfg, 2, device=torch.device("cpu"), amp_dtype=None, spent=0.0,
                        t0=t0, c0=time.process_time())
            times[s].append((time.perf_counter() - t0) / (state.steps_done - 3))
            if state.parallel is not None:
                state.parallel.close()
    print(f"{'threads':>7} {'shares':>6} {'batch':>5} {'ms/step':>8} {'crops/s':>8}")
    for (threads, shares, batch), ts in times.items():
        med = statistics.median(ts)
        print(f"{threads:>7} {shares:>6} {batch:>5} {med * 1e3:>8.1f} {batch / med:>8.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
