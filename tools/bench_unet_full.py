"""CPU seconds of the full-size UNET (width 64, 31 037 633 parameters) at scale=full's frame
size: one training step (forward, BCE, backward, Adam) and one inference pass per image.

    PYTHONPATH=python python tools/bench_unet_full.py                    # 288 x 544, batch 2
    PYTHONPATH=python python tools/bench_unet_full.py --batch 8 --threads 2 --steps 3

The images are random (the cost of a dense convolutional network does not depend on the pixel
values). The first step is a warm-up and not counted. Prints CPU seconds (this process, all
threads) and wall seconds per image, and from them a training epoch of ``--train-images`` plus
a test pass of ``--test-images`` (scale=full: 3380 and 820, Table 1), and the forward pass's
floating-point operations per image (``torch.utils.flop_counter``; a training step is about
three times that). The last line is JSON.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--width", type=int, default=64)
    ap.add_argument("--height", type=int, default=544)
    ap.add_argument("--image-width", type=int, default=288)
    ap.add_argument("--batch", type=int, default=2)
    ap.add_argument("--steps", type=int, default=2, help="timed training steps")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--train-images", type=int, default=3380)
    ap.add_argument("--test-images", type=int, default=820)
    a = ap.parse_args(argv)
    import torch
    from afrlift.vision.models import UNet

    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    model = UNet(width=a.width)
    params = sum(p.numel() for p in model.parameters())
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)
    x = torch.rand(a.batch, 3, a.height, a.image_width)
    y = (torch.rand(a.batch, 1, a.height, a.image_width) > 0.9).float()
    loss_fn = torch.nn.BCEWithLogitsLoss()

    def step():
        opt.zero_grad(set_to_none=True)
        loss = loss_fn(model(x), y)
        loss.backward()
        opt.step()

    model.train()
    step()                                       # warm-up
    c0, t0 = time.process_time(), time.perf_counter()
    for _ in range(a.steps):
        step()
    train_cpu = (time.process_time() - c0) / (a.steps * a.batch)
    train_wall = (time.perf_counter() - t0) / (a.steps * a.batch)
    model.eval()
    with torch.no_grad():
        model(x)                                 # warm-up
        c0, t0 = time.process_time(), time.perf_counter()
        for _ in range(a.steps):
            model(x)
    infer_cpu = (time.process_time() - c0) / (a.steps * a.batch)
    infer_wall = (time.perf_counter() - t0) / (a.steps * a.batch)
    epoch_cpu = train_cpu * a.train_images + infer_cpu * a.test_images
    from torch.utils.flop_counter import FlopCounterMode
    with torch.no_grad(), FlopCounterMode(display=False) as flops:
        model(x[:1])
    forward_gflop = flops.get_total_flops() / 1e9
    row = {"parameters": params, "image": [a.height, a.image_width], "batch": a.batch,
           "threads": a.threads, "train_cpu_s_per_image": round(train_cpu, 3),
           "train_wall_s_per_image": round(train_wall, 3),
           "infer_cpu_s_per_image": round(infer_cpu, 3), "infer_wall_s_per_image": round(infer_wall, 3),
           "epoch_cpu_s": round(epoch_cpu, 1), "forward_gflop_per_image": round(forward_gflop, 1), "train_images": a.train_images,
           "test_images": a.test_images, "load_1min": round(os.getloadavg()[0], 2)}
    print(f"UNET width {a.width} ({params:,} parameters), {a.height} x {a.image_width}, batch "
          f"{a.batch}, {a.threads} threads: train {train_cpu:.2f} CPU-s/image, inference "
          f"{infer_cpu:.2f} CPU-s/image; epoch of {a.train_images} + test {a.test_images}: "
          f"{epoch_cpu / 3600:.2f} CPU-hours")
    print(json.dumps(row))


if __name__ == "__main__":
    main()
