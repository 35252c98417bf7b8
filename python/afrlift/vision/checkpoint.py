"""Checkpoints: written atomically (``torch.save`` to a temporary file, then rename), read with
``torch.load(weights_only=True)`` so loading a checkpoint can never run code.

A checkpoint is a dict of tensors and plain values: format tag and version, model name and
constructor arguments, model / optimizer / scheduler / grad-scaler state, the epoch, early
stopping state, the history, the training config, the preprocessing and the threshold.
"""
from __future__ import annotations

import os
import pathlib

import torch

from afrlift._atomic import atomic_path
from afrlift.vision.models import build_model

CHECKPOINT_FORMAT = "afrlift.vision.segmentation"
CHECKPOINT_VERSION = 1


class CheckpointError(ValueError):
    """A checkpoint that is unreadable, of another format or version, or incomplete."""


def save_checkpoint(path: str | os.PathLike, state: dict) -> None:
    """Atomically write ``state`` (plus format and version tags) to ``path``."""
    state = {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, **state}
    with atomic_path(path) as tmp:
        torch.save(state, tmp)


def load_checkpoint(path: str | os.PathLike, map_location: str | torch.device = "cpu") -> dict:
    """Read a checkpoint safely (``weights_only=True``) and check its format and version."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {str(path)!r} does not exist")
    try:
        state = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as exc:  # torch raises several types for a damaged file
        raise CheckpointError(f"checkpoint {str(path)!r} is corrupt or not a weights-only "
                              f"checkpoint: {exc}") from exc
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"checkpoint {str(path)!r} is not an afrlift segmentation checkpoint")
    if state.get("version") != CHECKPOINT_VERSION:
        raise CheckpointError(f"checkpoint {str(path)!r} has version {state.get('version')!r}; "
                              f"this afrlift reads {CHECKPOINT_VERSION}")
    for key in ("model_name", "model_config", "model_state", "preprocess", "threshold"):
        if key not in state:
            raise CheckpointError(f"checkpoint {str(path)!r} lacks {key!r}")
    return state


def model_from_checkpoint(state: dict) -> torch.nn.Module:
    """Rebuild the network of a loaded checkpoint and load its weights (eval mode)."""
    model = build_model(state["model_name"], **state["model_config"])
    model.load_state_dict(state["model_state"])
    return model.eval()
