"""Benchmark: the whole reward of one frame (outlier removal, windows, share, Eq. 1) on one core.

Target: at most 15 ms per frame at laptop resolution (320 x 608 masks reduced by
``mask_pool`` 2 to 160 x 304 before the outlier removal). The frame is a mask-like image:
a thick discharge parabola across the window plus isolated speckle noise (what a segmenter's
false positives look like), at the article's white-pixel density. Prints milliseconds per frame
(median and 90th percentile over repeats) for several resolutions.

    PYTHONPATH=python python tools/bench_reward.py [--repeats 200]
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from afrlift.elevator.frames import WindowGeometry  # noqa: E402
from afrlift.reward import RewardConfig, frame_reward, regions_for_mask  # noqa: E402


def bench_geometry() -> WindowGeometry:
    """A 0.8 m x 0.5 m window with the reward window in its middle and the red region on the
    up-leg side below the lip (a plausible head; the numbers only set pixel boxes)."""
    return WindowGeometry(x_min=0.0, x_max=0.8, z_min=0.0, z_max=0.5, lip_x=0.45, lip_z=0.2,
                          reward_window=(0.15, 0.75, 0.05, 0.45),
                          fallback_region=(0.15, 0.45, 0.05, 0.2))


def parabola_mask(width: int, height: int, rng: np.random.Generator,
                  noise_fraction: float = 0.003) -> np.ndarray:
    """A band around a downward parabola (thickness ~6 % of the height) plus speckles."""
    rows, cols = np.mgrid[0:height, 0:width]
    x = cols / width
    centre = height * (0.15 + 1.6 * (x - 0.2) ** 2)
    band = np.abs(rows - centre) < 0.06 * height
    band &= rng.random((height, width)) < 0.7
    speck = rng.random((height, width)) < noise_fraction
    return band | speck


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=200)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    geo = bench_geometry()
    print(f"{'resolution':>12} {'pool':>4} {'white px':>9} {'eps px':>7} {'median ms':>10} {'p90 ms':>8}")
    # 320 x 608 reduced by 2: the laptop scale
    for w, h, pool in ((160, 96, 1), (160, 304, 1), (248, 160, 1), (496, 320, 1), (320, 608, 1),
                       (320, 608, 2)):
        cfg = RewardConfig(mask_pool=pool)
        mask = parabola_mask(w, h, rng)
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            regions = regions_for_mask(geo, mask.shape)  # part of the per-frame cost
            terms = frame_reward(mask, regions, speed=1.2, m_i=2.0, m_o=1.5, config=cfg)
            times.append(time.perf_counter() - t0)
        t = np.array(times) * 1e3
        print(f"{w:>5} x {h:<4} {pool:>4} {int(mask.sum()):>9} {cfg.eps_for(w // pool, h // pool):>7.2f} "
              f"{np.median(t):>10.2f} {np.percentile(t, 90):>8.2f}   "
              f"(share {terms.share:.3f}, outliers {terms.outlier_px}, R {terms.reward:+.3f})")


if __name__ == "__main__":
    main()
