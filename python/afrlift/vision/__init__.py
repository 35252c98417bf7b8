"""Vision stage: sprites (Algorithm 1), synthetic frames and masks (Algorithm 2), datasets,
segmentation networks (UNET, TransUNET), their training and metrics, and the Segmenter that
turns camera frames into material masks for the reward.

Main entry points::

    from afrlift.vision import Segmenter, models
    seg = Segmenter.from_checkpoint("runs/unet/best.pt")
    masks = seg.predict(frames)            # uint8 (N, H, W, 3) -> bool (N, H, W)
"""
from afrlift.vision import models
from afrlift.vision.camera import WindowCamera
from afrlift.vision.compositor import Compositor
from afrlift.vision.dataset import SegmentationDataset, build_dataset, load_manifest
from afrlift.vision.frame_style import FrameStyle, StyleRanges
from afrlift.vision.metrics import SegmentationScores, segmentation_scores
from afrlift.vision.models import TransUNet, UNet
from afrlift.vision.segmenter import Segmenter
from afrlift.vision.sprite_bank import SpriteBank, folder_sprite_bank, procedural_sprite_bank
from afrlift.vision.sprites import SeparationParams, Sprite, separate_background, sprites_from_folder
from afrlift.vision.train import TrainResult, train
from afrlift.vision.train_config import TrainConfig

__all__ = ["models", "UNet", "TransUNet", "Segmenter", "WindowCamera", "Compositor",
           "SegmentationDataset", "build_dataset", "load_manifest", "FrameStyle", "StyleRanges",
           "SegmentationScores", "segmentation_scores", "SpriteBank", "procedural_sprite_bank",
           "folder_sprite_bank", "SeparationParams", "Sprite", "separate_background",
           "sprites_from_folder", "train", "TrainResult", "TrainConfig"]
