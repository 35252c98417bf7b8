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

from afrlift._lazy import lazy_package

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


lazy_package(__name__, _WHERE, modules=("models",))


__all__ = ["models", "UNet", "TransUNet", "Segmenter", "WindowCamera", "Compositor",
           "SegmentationDataset", "build_dataset", "load_manifest", "FrameStyle", "StyleRanges",
           "SegmentationScores", "segmentation_scores", "SpriteBank", "procedural_sprite_bank",
           "folder_sprite_bank", "SeparationParams", "Sprite", "separate_background",
           "sprites_from_folder", "train", "TrainResult", "TrainConfig"]
