"""A stack of boolean masks as one small ``.npz``: the shape and the bits packed 8 per byte
(no pickle), written atomically. The format of the mask cache."""
from __future__ import annotations

import os

import numpy as np

from afrlift._atomic import atomic_path


def write_masks(path: str | os.PathLike, masks: np.ndarray) -> None:
    """Write ``masks`` (N, H, W) bool to ``path``."""
    arr = np.asarray(masks, dtype=bool)
    if arr.ndim != 3:
        raise ValueError(f"write_masks: masks must have shape (N, H, W), got {arr.shape}")
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(fh, shape=np.array(arr.shape), bits=np.packbits(arr.ravel()))


def read_masks(path: str | os.PathLike) -> list[np.ndarray]:
    """The masks written by :func:`write_masks`, as a list of (H, W) bool arrays; ValueError
    when the file holds fewer bits than its shape needs."""
    with np.load(path, allow_pickle=False) as z:
        n, h, w = (int(v) for v in z["shape"])
        packed = z["bits"]
    if packed.size * 8 < n * h * w:
        raise ValueError(f"mask file {os.fspath(path)!r} holds {packed.size * 8} bits, "
                         f"its shape {(n, h, w)} needs {n * h * w}")
    bits = np.unpackbits(packed)[: n * h * w]
    return list(bits.reshape(n, h, w).astype(bool))
