"""Vision stage: sprites (Algorithm 1), synthetic frames and masks (Algorithm 2), datasets,
segmentation networks (UNET, TransUNET), their training and metrics, and the Segmenter that
turns camera frames into material masks for the reward.

Main entry points::

    from afrlift.vision import Segmenter, models
    seg = Segmenter.from_checkpoint("runs/unet/best.pt")
    masks = seg.predict(frames)            # uint8 (N, H, W, 3) -> bool (N, H, W)

The names below are imported on first use (PEP 562): the camera geometry and the training
config are read by the reward and the config schema, which should not pay for torch.
"""
from __future__ import annotations

import importlib
import sys
import types

_WHERE = {
    "models": "afrlift.vision.models",
    "UNet": "afrlift.vision.models", "TransUNet": "afrlift.vision.models",
    "WindowCamera": "afrlift.vision.camera",
    "Compositor": "afrlift.vision.compositor",
    "SegmentationDataset": "afrlift.vision.dataset", "build_dataset": "afrlift.vision.dataset",
    "load_manifest": "afrlift.vision.dataset",
    "FrameStyle": "afrlift.vision.frame_style", "StyleRanges": "afrlift.vision.frame_style",
    "SegmentationScores": "afrlift.vision.metrics",
    "segmentation_scores": "afrlift.vision.metrics",
    "Segmenter": "afrlift.vision.segmenter",
    "SpriteBank": "afrlift.vision.sprite_bank", "folder_sprite_bank": "afrlift.vision.sprite_bank",
    "procedural_sprite_bank": "afrlift.vision.sprite_bank",
    "SeparationParams": "afrlift.vision.sprites", "Sprite": "afrlift.vision.sprites",
    "separate_background": "afrlift.vision.sprites",
    "sprites_from_folder": "afrlift.vision.sprites",
    "TrainResult": "afrlift.vision.train", "train": "afrlift.vision.train",
    "TrainConfig": "afrlift.vision.train_config",
}


def __getattr__(name: str):
    if name not in _WHERE:
        raise AttributeError(f"module 'afrlift.vision' has no attribute {name!r}")
    module = importlib.import_module(_WHERE[name])
    value = module if name == "models" else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))


class _VisionPackage(types.ModuleType):
    """``afrlift.vision.train`` is the function, as an eager ``from .train import train`` made
    it: importing the submodule of the same name binds the function, not the module."""

    def __setattr__(self, name: str, value) -> None:
        if name == "train" and isinstance(value, types.ModuleType):
            value = value.train
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _VisionPackage


__all__ = ["models", "UNet", "TransUNet", "Segmenter", "WindowCamera", "Compositor",
           "SegmentationDataset", "build_dataset", "load_manifest", "FrameStyle", "StyleRanges",
           "SegmentationScores", "segmentation_scores", "SpriteBank", "procedural_sprite_bank",
           "folder_sprite_bank", "SeparationParams", "Sprite", "separate_background",
           "sprites_from_folder", "train", "TrainResult", "TrainConfig"]
