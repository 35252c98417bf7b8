"""Inference copies of the segmentation networks with batch norm folded into the convolutions.

In eval mode a batch norm is a per-channel affine map, so ``BN(conv(x))`` equals one
convolution with rescaled weights and a bias. Folding removes a full pass over every feature
map, which is most of the time of a narrow UNET on the CPU (its layers are memory-bound).
The result equals the original to float32 rounding (about 1e-6 relative).
"""
from __future__ import annotations

import copy

from torch import nn
from torch.nn.utils.fusion import fuse_conv_bn_eval


def fold_batchnorm(model: nn.Module) -> nn.Module:
    """A copy of ``model`` in eval mode in which every ``Conv2d`` directly followed by a
    ``BatchNorm2d`` inside an ``nn.Sequential`` is one ``Conv2d`` (the BN becomes Identity).
    ``model`` itself is not changed; attributes such as ``config`` and ``stride`` are kept."""
    out = copy.deepcopy(model).eval()
    for seq in out.modules():
        if not isinstance(seq, nn.Sequential):
            continue
        for k in range(len(seq) - 1):
            conv, bn = seq[k], seq[k + 1]
            if isinstance(conv, nn.Conv2d) and isinstance(bn, nn.BatchNorm2d) and bn.track_running_stats:
                seq[k] = fuse_conv_bn_eval(conv, bn)
                seq[k + 1] = nn.Identity()
    return out
