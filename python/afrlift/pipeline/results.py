"""What every stage result shares: a frozen dataclass of plain values, saved as JSON.

``to_dict`` gives JSON types only (numpy scalars and arrays, paths and tuples become numbers,
lists and strings); ``from_dict`` builds the result back from them, so ``load(save(r)) == r``
for the fields a result holds.
"""
from __future__ import annotations

import dataclasses
import json
import pathlib

import numpy as np

from afrlift._atomic import write_text_atomic


def plain(o):
    """``o`` as JSON types (dataclasses as dicts, tuples as lists, numpy as Python)."""
    if dataclasses.is_dataclass(o) and not isinstance(o, type):
        return {f.name: plain(getattr(o, f.name)) for f in dataclasses.fields(o)}
    if isinstance(o, dict):
        return {str(k): plain(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [plain(v) for v in o]
    if isinstance(o, np.ndarray):
        return plain(o.tolist())
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    if isinstance(o, pathlib.PurePath):
        return str(o)
    return o


def write_json(path: pathlib.Path, obj) -> None:
    """``obj`` (through :func:`plain`) as indented JSON, written atomically."""
    write_text_atomic(path, json.dumps(plain(obj), indent=1, default=str))


class StageResult:
    """Mixin of the stages' frozen result dataclasses."""

    def to_dict(self) -> dict:
        return plain(self)

    @classmethod
    def from_dict(cls, d: dict):
        kw = {}
        for f in dataclasses.fields(cls):
            if f.name in d:
                v = d[f.name]
                kw[f.name] = tuple(v) if isinstance(v, list) and "tuple" in str(f.type) else v
        return cls(**kw)

    def save(self, path: str | pathlib.Path) -> None:
        write_json(pathlib.Path(path), self)

    @classmethod
    def load(cls, path: str | pathlib.Path):
        return cls.from_dict(json.loads(pathlib.Path(path).read_text()))
