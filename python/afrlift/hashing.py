"""Content keys: the one way afrlift names a cached artifact by what determines it.

:func:`content_key` hashes a JSON-serialisable description (keys sorted, compact separators)
and keeps 16 hex digits (64 bits: no collision among the artifacts of one cache); every
pipeline cache (datasets, segmenters, masks, agents) is keyed this way. :func:`sha256_file`
is the full digest of a file's bytes, for artifacts identified by their content (checkpoints,
PNGs). Every stage may import this module.
"""
from __future__ import annotations

import hashlib
import json
import os

KEY_DIGITS = 16
"""Hex digits of a content key."""


def content_key(obj, n: int = KEY_DIGITS) -> str:
    """Stable short hash of a JSON-serialisable object (dict keys sorted, so order-free)."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:n]


def sha256_file(path: str | os.PathLike) -> str:
    """SHA-256 of a file's bytes (hex, 64 digits), read in 1 MiB chunks."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()
