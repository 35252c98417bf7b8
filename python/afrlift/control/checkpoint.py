"""Atomic checkpoints of A3C training: model and optimizer state_dicts plus progress counters.

Written with ``torch.save`` to a temporary file beside the target and renamed onto it, so a crash
leaves the previous checkpoint intact; read with ``torch.load(weights_only=True)`` (tensors,
numbers, strings, lists and dicts only; no pickled objects).
"""
from __future__ import annotations

import os
import pathlib

import torch

from afrlift._atomic import atomic_path

CHECKPOINT_VERSION = 1


def save_checkpoint(path: str | os.PathLike, model: torch.nn.Module, optimizer, progress: dict) -> None:
    """Save {"version", "model", "optimizer", "progress"}; ``progress`` holds plain values."""
    payload = {"version": CHECKPOINT_VERSION, "model": model.state_dict(),
               "optimizer": optimizer.state_dict(), "progress": progress}
    with atomic_path(path) as tmp:
        torch.save(payload, tmp)


def load_checkpoint(path: str | os.PathLike) -> dict:
    """Load a checkpoint written by :func:`save_checkpoint` (weights only)."""
    path = pathlib.Path(path)
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for corrupt files
        raise ValueError(f"checkpoint {str(path)!r} is corrupt or not a weights-only "
                         f"checkpoint: {exc}") from exc
    if not isinstance(payload, dict) or payload.get("version") != CHECKPOINT_VERSION:
        raise ValueError(f"checkpoint {str(path)!r} has version "
                         f"{payload.get('version') if isinstance(payload, dict) else None!r}; "
                         f"this afrlift reads version {CHECKPOINT_VERSION}")
    return payload
