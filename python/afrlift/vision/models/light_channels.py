"""Light channels: copies of the frame freed of its own local light, beside the frame itself.

A camera's gain, a gradient of light across the window and vignetting multiply the frame by a
slowly varying factor; a colour cast multiplies each channel by its own. The network sees the
frame and, for each kind asked for, the frame divided by a local mean of it (over a window of
about ``cell * reach`` px), which such factors leave nearly unchanged: dark chips in a dim
corner look as they do in a bright one. The raw frame stays, so what the division loses (the
absolute brightness that tells a chip from a pale casing) is still there.

Kinds: ``"brightness"`` divides all three channels by the local luminance (hue kept);
``"colour"`` divides each channel by its own local mean (a local grey world: a colour cast
removed with the hue it shifts); ``"contrast"`` is a local contrast normalisation of each
channel's logarithm (its local mean taken away, divided by its local spread), which a tone
curve (gamma) leaves unchanged as well as gain, gradient, vignetting and colour cast: in the
logarithm a gain is a shift and a gamma a scale. Parameter-free; part of the network, so
training, inference and a checkpoint agree by construction.
"""
from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from afrlift.validation import require, require_choice
from afrlift.vision.choices import LIGHT_KINDS

LUMA = (0.299, 0.587, 0.114)  # ITU-R BT.601, as OpenCV's RGB -> grey
FLOOR = 0.02  # keeps the ratio finite where the frame is black (a dark value of 8-bit 5 / 255)


def local_mean(x: torch.Tensor, cell: int, reach: int) -> torch.Tensor:
    """Per channel, the mean of ``x`` (N, C, H, W) over cells of ``cell`` px, smoothed over
    ``reach`` x ``reach`` cells and drawn back at full size (bilinear): a blur of about
    ``cell * reach`` px at the cost of one pass over the frame."""
    h, w = x.shape[-2:]
    small = F.avg_pool2d(x, cell, ceil_mode=True)
    small = F.avg_pool2d(small, reach, stride=1, padding=reach // 2, count_include_pad=False)
    return F.interpolate(small, size=(h, w), mode="bilinear", align_corners=False)


def divided_by_light(x: torch.Tensor, kind: str, cell: int = 8, reach: int = 5) -> torch.Tensor:
    """``x`` (N, 3, H, W) in [0, 1] divided by its local light of ``kind`` (see the module),
    scaled so that a frame at its local mean gives about 0.5, and clipped to [0, 2]."""
    if kind == "brightness":
        luma = LUMA[0] * x[:, 0:1] + LUMA[1] * x[:, 1:2] + LUMA[2] * x[:, 2:3]
        light = local_mean(luma, cell, reach)
    else:
        light = local_mean(x, cell, reach)
    return (x * (0.5 / (light + FLOOR))).clamp(0.0, 2.0)


CONTRAST_SPREAD_FLOOR = 0.1
"""Added to the local spread of the logarithm (a spread of 0.1 is a 10 % variation): a flat
casing keeps its sensor noise small instead of being stretched to full contrast."""


def log_contrast(x: torch.Tensor, cell: int = 8, reach: int = 5) -> torch.Tensor:
    """Per channel, (log x - its local mean) / (local spread + floor), clipped to [-3, 3] and
    divided by 3: gain, gamma, gradient, vignetting and colour cast do not change it."""
    lg = torch.log(x + FLOOR)
    mean = local_mean(lg, cell, reach)
    spread = (local_mean(lg * lg, cell, reach) - mean * mean).clamp_min(0.0).sqrt()
    return ((lg - mean) / (spread + CONTRAST_SPREAD_FLOOR)).clamp(-3.0, 3.0) * (1.0 / 3.0)


def light_copy(x: torch.Tensor, kind: str, cell: int = 8, reach: int = 5) -> torch.Tensor:
    """The copy of ``x`` (N, 3, H, W) that light channel ``kind`` gives (see the module)."""
    if kind == "contrast":
        return log_contrast(x, cell, reach)
    return divided_by_light(x, kind, cell, reach)


class LightChannels(nn.Module):
    """(N, 3, H, W) -> (N, 3 * (1 + len(kinds)), H, W): the frame, then one copy per kind in
    ``kinds`` (:func:`light_copy`; an empty tuple: the frame alone)."""

    def __init__(self, kinds=(), cell: int = 8, reach: int = 5) -> None:
        super().__init__()
        require(isinstance(kinds, (list, tuple)), "", "light_channels", kinds,
                f"a list of {', '.join(LIGHT_KINDS)}")
        for k in kinds:
            require_choice("", "light_channels", k, LIGHT_KINDS)
        require(len(set(kinds)) == len(kinds), "", "light_channels", list(kinds), "each kind once")
        self.kinds = tuple(kinds)
        self.cell, self.reach = cell, reach

    def channels(self, in_channels: int) -> int:
        return in_channels * (1 + len(self.kinds))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if not self.kinds:
            return x
        return torch.cat([x] + [light_copy(x, k, self.cell, self.reach) for k in self.kinds], dim=1)
