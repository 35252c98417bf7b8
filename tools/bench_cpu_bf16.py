#!/usr/bin/env python3
"""Seconds per training step of a UNET on the CPU in float32 and under bfloat16 autocast
(prints; asserts nothing).

``TrainConfig.amp="auto"`` picks bf16 on CPUs with bf16 instructions (:mod:`afrlift.vision.amp`)
without timing anything; this tool times both precisions on the machine at hand, on a copy of
the network (its weights and batch-norm statistics are untouched), the first step of each as a
warm-up. Both the wall time and the process's CPU time are printed (on a shared machine the
wall time also counts waiting for a core).

    python tools/bench_cpu_bf16.py --width 8 --size 96x160 --batch 4 --threads 2
"""
from __future__ import annotations

import argparse
import copy
import json
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))

import torch  # noqa: E402
from torch import nn  # noqa: E402

from afrlift.vision.amp import autocast, cpu_bf16_instructions  # noqa: E402
from afrlift.vision.preprocess import to_network_layout, to_target  # noqa: E402


def measure_cpu_bf16(model: nn.Module, images: torch.Tensor, masks: torch.Tensor, steps: int = 3) -> dict:
    """Seconds per training step (forward + backward) in float32 and under bfloat16 autocast on
    the CPU, the least of ``steps`` steps after a warm-up, in wall time (``*_s_per_step``) and
    in CPU time of this process (``*_cpu_s_per_step``), on a copy of ``model``."""
    probe = copy.deepcopy(model).train()
    loss_fn = nn.BCEWithLogitsLoss()
    result = {}
    for name, dtype in (("fp32", None), ("bf16", torch.bfloat16)):
        wall, cpu = [], []
        for k in range(steps + 1):  # the first step warms up and is not counted
            t0, c0 = time.perf_counter(), time.process_time()
            with autocast(torch.device("cpu"), dtype):
                loss = loss_fn(probe(to_network_layout(images)).float(), to_target(masks))
            loss.backward()
            probe.zero_grad(set_to_none=True)
            if k:
                wall.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
        result[f"{name}_s_per_step"] = min(wall)
        result[f"{name}_cpu_s_per_step"] = min(cpu)
    return result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--width", type=int, default=8, help="UNET width")
    ap.add_argument("--size", default="96x160", help="image HxW")
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=3)
    args = ap.parse_args(argv)
    from afrlift.vision.models import UNet
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    h, w = (int(v) for v in args.size.split("x"))
    images = torch.rand(args.batch, 3, h, w)
    masks = (torch.rand(args.batch, 1, h, w) > 0.9).float()
    t = measure_cpu_bf16(UNet(width=args.width), images, masks, steps=args.steps)
    print(json.dumps({"cpu_bf16_instructions": list(cpu_bf16_instructions()), "threads": args.threads,
                      "width": args.width, "size": [h, w], "batch": args.batch, **t,
                      "bf16_speedup_cpu": t["fp32_cpu_s_per_step"] / t["bf16_cpu_s_per_step"]}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
