"""UNET (article Section 2.1.3, Figure 7): 4 downsampling and 4 upsampling blocks.

Each block is two 3×3 convolutions, each followed by batch norm and ReLU (the convolutions have
no bias: batch norm's shift makes it redundant). Down: block then 2×2 max pool. A bottleneck
block at the lowest resolution. Up: a 2×2 transposed convolution halves the channels and doubles
the size, the skip connection of the same level is concatenated, then a block. A 1×1
convolution gives one logit per pixel. With ``width=64`` (64-128-256-512, bottleneck 1024) and
3 input channels this is exactly Table 1's 31,037,633 trainable parameters.

``widths`` (optional) gives the channels of each level explicitly instead of
``width * 2**level`` (e.g. ``(4, 16, 32, 64)``: a thin full-resolution level, which is where
nearly all the compute of a small UNET goes); its length is then the depth.

``patch_size`` (optional, default 1 = the article's network) puts a patchify stem in front: a
stride-p p×p convolution (with batch norm and ReLU) maps each p×p patch of the frame to the
first level's channels, and a stride-p p×p transposed convolution maps the first level back to
one logit per input pixel (a learned sub-pixel output). The blocks then run on 1/p² of the
pixels, so a frame of twice the resolution costs about what the plain net costs at the lower
one, while the stem and the output still see and draw every pixel: the outlines of small
particles, where the dice is decided, keep the camera's full resolution (docs/vision.md).

``light_channels`` (optional, default none = the article's network) gives the net, beside the
frame, copies of it divided by its local light or its local log contrast
(models/light_channels.py: ``"brightness"``, ``"colour"``, ``"contrast"``), so that a dimmer,
tinted or unevenly lit camera, or another tone curve, looks to it like the training frames did
(docs/vision.md).

Input (N, in_channels, H, W) with H and W divisible by patch_size * 2**depth; output logits
(N, out_channels, H, W).
"""
from __future__ import annotations

import torch
from torch import nn

from afrlift.validation import require, require_number
from afrlift.vision.choices import unet_stride
from afrlift.vision.models.light_channels import LightChannels


class DoubleConv(nn.Sequential):
    """(3×3 conv, BN, ReLU) × 2: (N, c_in, H, W) -> (N, c_out, H, W)."""

    def __init__(self, c_in: int, c_out: int) -> None:
        super().__init__(
            nn.Conv2d(c_in, c_out, 3, padding=1, bias=False), nn.BatchNorm2d(c_out), nn.ReLU(inplace=True),
            nn.Conv2d(c_out, c_out, 3, padding=1, bias=False), nn.BatchNorm2d(c_out), nn.ReLU(inplace=True))


class UNet(nn.Module):
    """UNET with ``depth`` levels (4 in the article) of base width ``width`` (64 in the article),
    or with the channels of each level given by ``widths`` (then ``width`` and ``depth`` are
    taken from it).

    Stores its constructor arguments (``config``) so a checkpoint can rebuild it."""

    def __init__(self, in_channels: int = 3, width: int = 64, depth: int = 4, out_channels: int = 1,
                 widths: tuple[int, ...] | list[int] | None = None, patch_size: int = 1,
                 light_channels: tuple[str, ...] | list[str] = ()) -> None:
        super().__init__()
        require_number("", "in_channels", in_channels, 1, 64, integer=True)
        require_number("", "out_channels", out_channels, 1, 64, integer=True)
        if widths is not None:
            require(isinstance(widths, (tuple, list)) and 1 <= len(widths) <= 8, "", "widths", widths,
                    "a list of 1 to 8 channel counts", sentence=True)
            for k, c in enumerate(widths):
                require_number("", f"widths[{k}]", c, 1, 1024, integer=True)
            width, depth = int(widths[0]), len(widths)
        require_number("", "width", width, 1, 1024, integer=True)
        require_number("", "depth", depth, 1, 8, integer=True)
        require_number("", "patch_size", patch_size, 1, 8, integer=True)
        self.config = {"in_channels": int(in_channels), "width": int(width), "depth": int(depth),
                       "out_channels": int(out_channels)}
        if widths is not None:
            self.config["widths"] = [int(c) for c in widths]
        if patch_size > 1:
            self.config["patch_size"] = int(patch_size)
        self.light = LightChannels(light_channels)
        require(not light_channels or in_channels == 3, "", "in_channels", in_channels,
                "3 (RGB) with light_channels")
        if light_channels:
            self.config["light_channels"] = list(light_channels)
        chans = list(self.config.get("widths") or [width * 2 ** k for k in range(depth)])
        c = self.light.channels(in_channels)
        self.stem = nn.Identity()
        if patch_size > 1:
            self.stem = nn.Sequential(nn.Conv2d(c, chans[0], patch_size, stride=patch_size, bias=False),
                                      nn.BatchNorm2d(chans[0]), nn.ReLU(inplace=True))
            c = chans[0]
        self.downs = nn.ModuleList()
        for ch in chans:
            self.downs.append(DoubleConv(c, ch))
            c = ch
        self.pool = nn.MaxPool2d(2)
        self.bottleneck = DoubleConv(chans[-1], chans[-1] * 2)
        self.ups = nn.ModuleList()
        self.up_blocks = nn.ModuleList()
        below = chans[-1] * 2                    # channels coming up from the level below
        for ch in reversed(chans):
            self.ups.append(nn.ConvTranspose2d(below, ch, 2, stride=2))
            self.up_blocks.append(DoubleConv(ch * 2, ch))
            below = ch
        self.head = (nn.ConvTranspose2d(chans[0], out_channels, patch_size, stride=patch_size)
                     if patch_size > 1 else nn.Conv2d(chans[0], out_channels, 1))

    @staticmethod
    def stride_for(width: int = 64, depth: int = 4, widths=None, patch_size: int = 1, **_) -> int:
        """The stride of a UNet built with these keyword arguments (the others are ignored):
        patch_size * 2**depth, the depth being ``len(widths)`` where widths are given."""
        return unet_stride(width=width, depth=depth, widths=widths, patch_size=patch_size)

    @property
    def stride(self) -> int:
        """H and W of the input must be multiples of this."""
        return self.stride_for(**self.config)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        s = self.stride
        if x.shape[-1] % s or x.shape[-2] % s:
            raise ValueError(f"UNet input H x W must be multiples of {s}, got {tuple(x.shape[-2:])}")
        x = self.stem(self.light(x))
        skips = []
        for down in self.downs:
            x = down(x)
            skips.append(x)
            x = self.pool(x)
        x = self.bottleneck(x)
        for up, block, skip in zip(self.ups, self.up_blocks, reversed(skips)):
            x = block(torch.cat([skip, up(x)], dim=1))
        return self.head(x)
