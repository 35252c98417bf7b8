"""Segmentation networks: :class:`UNet` (article Section 2.1.3) and :class:`TransUNet` (2.1.4).

Both map a float image batch (N, in_channels, H, W) in [0, 1] to mask logits (N, 1, H, W);
``build_model(name, **kwargs)`` builds either by name (as stored in checkpoints).
"""
from afrlift.validation import require_choice
from afrlift.vision.models.transunet import TransUNet
from afrlift.vision.models.unet import UNet

MODELS = {"unet": UNet, "transunet": TransUNet}


def build_model(name: str, **kwargs):
    """``UNet`` or ``TransUNet`` by name ("unet" / "transunet") with its keyword arguments."""
    require_choice("", "model name", name, tuple(MODELS))
    return MODELS[name](**kwargs)


def count_parameters(model) -> int:
    """Number of trainable parameters."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)


__all__ = ["UNet", "TransUNet", "build_model", "count_parameters", "MODELS"]
