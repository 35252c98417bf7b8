"""Table 1 preprocessing, shared by training and inference: a median filter (smooth transitions
between particles and background, edges kept), then pixel values scaled to [0, 1]."""
from __future__ import annotations

import cv2
import numpy as np
import torch

from afrlift.validation import require_choice
from afrlift.vision.choices import MEDIAN_KSIZES


def preprocess(images: np.ndarray, median_ksize: int = 3) -> np.ndarray:
    """uint8 RGB (H, W, 3) or (N, H, W, 3) -> float32 (3, H, W) or (N, 3, H, W) in [0, 1].

    ``median_ksize``: aperture of the median filter in px (0 or 1: none)."""
    arr = np.asarray(images)
    single = arr.ndim == 3
    arr = median_filtered(arr[None] if single else arr, median_ksize)
    out = arr.transpose(0, 3, 1, 2).astype(np.float32) / 255.0
    return out[0] if single else np.ascontiguousarray(out)


def median_filtered(images: np.ndarray, median_ksize: int) -> np.ndarray:
    """uint8 RGB (N, H, W, 3), checked, each image median-filtered (``median_ksize`` 0 or 1:
    returned as is)."""
    require_choice("", "median_ksize", median_ksize, MEDIAN_KSIZES)
    arr = np.asarray(images)
    if arr.ndim != 4 or arr.shape[-1] != 3 or arr.dtype != np.uint8:
        raise ValueError(f"images must be uint8 (H, W, 3) or (N, H, W, 3), got {arr.dtype} {arr.shape}")
    if median_ksize > 1:
        arr = np.stack([cv2.medianBlur(np.ascontiguousarray(a), median_ksize) for a in arr])
    return arr


def network_input(images: np.ndarray, median_ksize: int = 3,
                  device: torch.device | str = "cpu") -> torch.Tensor:
    """uint8 RGB (N, H, W, 3) -> what the network takes: float32 (N, 3, H, W) in [0, 1],
    channels-last, on ``device``; value for value ``to_network_layout(preprocess(images))``.

    The frames are already channels-last in memory, so the (N, 3, H, W) tensor is a permuted
    view of them, converted and scaled once: no transpose to NCHW and back (one core, one frame:
    0.34 -> 0.13 ms at 160 x 304, 1.4 -> 0.44 ms at 320 x 608)."""
    arr = np.ascontiguousarray(median_filtered(images, median_ksize))
    return to_network_layout(torch.from_numpy(arr).permute(0, 3, 1, 2), device)


def to_network_layout(x: torch.Tensor, device: torch.device | str = "cpu") -> torch.Tensor:
    """A batch (N, 3, H, W) as the networks take it, in training and inference alike: on
    ``device`` and channels-last (NHWC), the layout oneDNN's convolutions are fastest in (a
    width-8 UNET trains 1.6x and infers 1.5x faster with it on the CPU, docs/vision.md).

    A uint8 batch (:class:`~afrlift.vision.dataset.SegmentationDataset` keeps its images so, a
    quarter of float32's memory) is scaled to [0, 1] here, value for value as :func:`preprocess`
    scales it."""
    x = x.to(device)
    if x.dtype == torch.uint8:
        x = x.to(torch.float32).div_(255.0)
    return x.contiguous(memory_format=torch.channels_last)


def to_target(y: torch.Tensor, device: torch.device | str = "cpu") -> torch.Tensor:
    """A batch of masks (N, 1, H, W) of 0/1, any dtype, as the loss takes them: float32 on
    ``device``."""
    return y.to(device, torch.float32)
