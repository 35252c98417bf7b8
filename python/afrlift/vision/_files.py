"""PNG and hash helpers shared by the sprite bank and the datasets (no pickle anywhere)."""
from __future__ import annotations

import hashlib
import json
import os
import pathlib

import cv2
import numpy as np

from afrlift._atomic import write_bytes_atomic
from afrlift.hashing import sha256_file  # noqa: F401  (re-exported for the dataset and sprite bank)


def encode_png(image: np.ndarray) -> bytes:
    """uint8 RGB (H, W, 3), RGBA (H, W, 4) or grey (H, W) / bool (H, W) -> PNG bytes."""
    img = np.asarray(image)
    if img.dtype == bool:
        img = img.astype(np.uint8) * 255
    if img.ndim == 3 and img.shape[2] == 3:
        img = cv2.cvtColor(img, cv2.COLOR_RGB2BGR)
    elif img.ndim == 3 and img.shape[2] == 4:
        img = cv2.cvtColor(img, cv2.COLOR_RGBA2BGRA)
    ok, buf = cv2.imencode(".png", img)
    if not ok:
        raise ValueError(f"could not encode an image of shape {img.shape} as PNG")
    return buf.tobytes()


def write_png(path: str | os.PathLike, image: np.ndarray) -> str:
    """Write a PNG atomically; returns the SHA-256 of the bytes written."""
    data = encode_png(image)
    write_bytes_atomic(path, data)
    return hashlib.sha256(data).hexdigest()


def read_png(path: str | os.PathLike, mode: str) -> np.ndarray | None:
    """Read a PNG as "rgb" (H, W, 3), "rgba" (H, W, 4) or "grey" (H, W) uint8; None if unreadable."""
    path = pathlib.Path(path)
    try:
        data = np.fromfile(path, dtype=np.uint8)
    except OSError:
        return None
    if data.size == 0:
        return None
    flag = {"rgb": cv2.IMREAD_COLOR, "rgba": cv2.IMREAD_UNCHANGED, "grey": cv2.IMREAD_GRAYSCALE}[mode]
    img = cv2.imdecode(data, flag)
    if img is None:
        return None
    if mode == "rgb":
        return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)
    if mode == "rgba":
        if img.ndim != 3 or img.shape[2] != 4:
            return None
        return cv2.cvtColor(img, cv2.COLOR_BGRA2RGBA)
    return img


def read_versioned_json(path: pathlib.Path, version: int, what: str, error: type) -> dict:
    """Read the JSON index ``path`` of ``what`` (a dataset, a sprite bank); raise ``error``
    when it is unreadable or written by another format ``version``."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise error(f"{what} {str(path.parent)!r} has no readable {path.name}: {exc}") from exc
    if not isinstance(data, dict) or data.get("version") != version:
        found = data.get("version") if isinstance(data, dict) else None
        raise error(f"{what} {str(path.parent)!r} has version {found!r}; this afrlift reads {version}")
    return data
