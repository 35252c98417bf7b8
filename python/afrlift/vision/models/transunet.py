"""TransUNET (article Section 2.1.4, Figure 8): a CNN encoder, a transformer, a CNN decoder.

* 3 CNN downsampling blocks (two 3×3 conv + BN + ReLU, then 2×2 max pool), whose outputs before
  pooling are the skip connections (at 1, 1/2 and 1/4 of the input size);
* patch embedding: a ``patch_size``×``patch_size`` convolution with that stride (a linear
  projection of each patch of the 1/8 feature map) to ``embed_dim`` tokens, plus a learned
  positional embedding kept as a (embed_dim, gh, gw) grid for the build size ``img_size``, and
  interpolated bilinearly for any other input size;
* ``num_layers`` (8) transformer layers, each LayerNorm -> multi-head self-attention -> residual,
  LayerNorm -> MLP (GELU) -> residual, and a final LayerNorm;
* the tokens reshaped back to a (embed_dim, H/s, W/s) map and a 3×3 conv to ``decoder_width``;
* 4 upsampling blocks (2×2 transposed conv, concat the skip of that size where there is one,
  two 3×3 conv + BN + ReLU): 1/s -> 1/8 -> 1/4 (skip) -> 1/2 (skip) -> 1 (skip);
* a 1×1 convolution to one logit per pixel.

Total stride s = 8 · ``patch_size``: the input H and W must be multiples of it (496×320 is, for
the default patch size 2). The defaults give 149,824,097 trainable parameters, 0.003 % above
Table 1's 149,820,143 (the article does not list its layer sizes; ``mlp_dim=6356`` is the one
size chosen to land there, everything else is a round ViT-L-like width).

Input (N, in_channels, H, W); output logits (N, 1, H, W).
"""
from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from afrlift.validation import require, require_number
from afrlift.vision.models.unet import DoubleConv


class TransformerLayer(nn.Module):
    """Pre-norm transformer encoder layer on tokens (N, T, D) -> (N, T, D)."""

    def __init__(self, dim: int, heads: int, mlp_dim: int, dropout: float) -> None:
        super().__init__()
        self.norm1 = nn.LayerNorm(dim)
        self.attn = nn.MultiheadAttention(dim, heads, dropout=dropout, batch_first=True)
        self.norm2 = nn.LayerNorm(dim)
        self.mlp = nn.Sequential(nn.Linear(dim, mlp_dim), nn.GELU(), nn.Dropout(dropout),
                                 nn.Linear(mlp_dim, dim), nn.Dropout(dropout))
        self.drop = nn.Dropout(dropout)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = self.norm1(x)
        x = x + self.drop(self.attn(h, h, h, need_weights=False)[0])
        return x + self.mlp(self.norm2(x))


class UpBlock(nn.Module):
    """2×2 transposed conv (c_in -> c_out, size × 2), concat an optional skip (c_skip), DoubleConv."""

    def __init__(self, c_in: int, c_skip: int, c_out: int) -> None:
        super().__init__()
        self.up = nn.ConvTranspose2d(c_in, c_out, 2, stride=2)
        self.conv = DoubleConv(c_out + c_skip, c_out)

    def forward(self, x: torch.Tensor, skip: torch.Tensor | None) -> torch.Tensor:
        x = self.up(x)
        if skip is not None:
            x = torch.cat([skip, x], dim=1)
        return self.conv(x)


class TransUNet(nn.Module):
    """TransUNET; defaults are the article's size. ``widths``: channels of the 3 CNN blocks;
    ``img_size``: (H, W) the positional embedding is built for (Table 1: 320 × 496)."""

    def __init__(self, in_channels: int = 3, widths: tuple[int, int, int] = (64, 128, 256),
                 embed_dim: int = 1024, num_layers: int = 8, num_heads: int = 16, mlp_dim: int = 6356,
                 patch_size: int = 2, decoder_width: int = 512, img_size: tuple[int, int] = (320, 496),
                 dropout: float = 0.1, out_channels: int = 1) -> None:
        super().__init__()
        require_number("", "in_channels", in_channels, 1, 64, integer=True)
        widths = tuple(int(w) for w in widths)
        require(len(widths) == 3, "", "widths", widths, "3 channel counts (one per CNN block)", sentence=True)
        for k, w in enumerate(widths):
            require_number("", f"widths[{k}]", w, 1, 4096, integer=True)
        require_number("", "embed_dim", embed_dim, 1, 8192, integer=True)
        require_number("", "num_layers", num_layers, 1, 64, integer=True)
        require_number("", "num_heads", num_heads, 1, 256, integer=True)
        if embed_dim % num_heads:
            raise ValueError(f"embed_dim ({embed_dim}) must be divisible by num_heads ({num_heads})")
        require_number("", "mlp_dim", mlp_dim, 1, 65536, integer=True)
        require_number("", "patch_size", patch_size, 1, 32, integer=True)
        require_number("", "decoder_width", decoder_width, 8, 8192, integer=True)
        require_number("", "dropout", dropout, 0.0, 0.9)
        stride = 8 * patch_size
        img_size = tuple(int(v) for v in img_size)
        if len(img_size) != 2 or img_size[0] % stride or img_size[1] % stride or min(img_size) <= 0:
            raise ValueError(f"img_size must be (H, W) multiples of the total stride {stride}, got {img_size!r}")
        self.config = {"in_channels": int(in_channels), "widths": list(widths), "embed_dim": int(embed_dim),
                       "num_layers": int(num_layers), "num_heads": int(num_heads), "mlp_dim": int(mlp_dim),
                       "patch_size": int(patch_size), "decoder_width": int(decoder_width),
                       "img_size": list(img_size), "dropout": float(dropout), "out_channels": int(out_channels)}
        c1, c2, c3 = widths
        self.down1 = DoubleConv(in_channels, c1)
        self.down2 = DoubleConv(c1, c2)
        self.down3 = DoubleConv(c2, c3)
        self.pool = nn.MaxPool2d(2)
        self.patch_embed = nn.Conv2d(c3, embed_dim, patch_size, stride=patch_size)
        gh, gw = img_size[0] // stride, img_size[1] // stride
        self.pos_embed = nn.Parameter(torch.zeros(1, embed_dim, gh, gw))
        nn.init.trunc_normal_(self.pos_embed, std=0.02)
        self.pos_drop = nn.Dropout(dropout)
        self.layers = nn.ModuleList([TransformerLayer(embed_dim, num_heads, mlp_dim, dropout)
                                     for _ in range(num_layers)])
        self.norm = nn.LayerNorm(embed_dim)
        self.bridge = nn.Sequential(nn.Conv2d(embed_dim, decoder_width, 3, padding=1, bias=False),
                                    nn.BatchNorm2d(decoder_width), nn.ReLU(inplace=True))
        # four upsampling blocks: the first undoes the patch stride (repeated ×2 steps when
        # patch_size > 2 would not be a single block, so patch_size > 2 upsamples it in one go)
        self.up1 = UpBlock(decoder_width, 0, c3) if patch_size == 2 else None
        self.up1_any = None
        if patch_size != 2:
            self.up1_any = nn.Sequential(
                nn.Upsample(scale_factor=patch_size, mode="bilinear", align_corners=False),
                DoubleConv(decoder_width, c3))
        self.up2 = UpBlock(c3, c3, c3)
        self.up3 = UpBlock(c3, c2, c2)
        self.up4 = UpBlock(c2, c1, c1)
        self.head = nn.Conv2d(c1, out_channels, 1)

    @property
    def stride(self) -> int:
        """H and W of the input must be multiples of this."""
        return 8 * self.config["patch_size"]

    def _positions(self, gh: int, gw: int) -> torch.Tensor:
        pe = self.pos_embed
        if pe.shape[-2:] != (gh, gw):  # another input size than the build size
            pe = F.interpolate(pe, size=(gh, gw), mode="bilinear", align_corners=False)
        return pe.flatten(2).transpose(1, 2)  # (1, T, D)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        s = self.stride
        if x.shape[-1] % s or x.shape[-2] % s:
            raise ValueError(f"TransUNet input H x W must be multiples of {s}, got {tuple(x.shape[-2:])}")
        s1 = self.down1(x)
        s2 = self.down2(self.pool(s1))
        s3 = self.down3(self.pool(s2))
        t = self.patch_embed(self.pool(s3))            # (N, D, gh, gw)
        n, d, gh, gw = t.shape
        tokens = self.pos_drop(t.flatten(2).transpose(1, 2) + self._positions(gh, gw))
        for layer in self.layers:
            tokens = layer(tokens)
        t = self.norm(tokens).transpose(1, 2).reshape(n, d, gh, gw)
        y = self.bridge(t)
        y = self.up1(y, None) if self.up1 is not None else self.up1_any(y)
        y = self.up2(y, s3)
        y = self.up3(y, s2)
        y = self.up4(y, s1)
        return self.head(y)
