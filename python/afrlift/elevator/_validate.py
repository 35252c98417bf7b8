"""Validation helpers: raise ValueError naming the key, the value and the allowed range."""
from __future__ import annotations

import math
from typing import Any, Iterable


def check_range(owner: str, name: str, value: Any, lo: float, hi: float, *,
                lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``float(value)`` if it is a finite real in the range, else raise ValueError."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok:
        ok = (value > lo if lo_open else value >= lo) and (value < hi if hi_open else value <= hi)
    if not ok:
        lb, rb = ("(" if lo_open else "["), (")" if hi_open else "]")
        raise ValueError(f"{owner}.{name} = {value!r} is outside the allowed range {lb}{lo}, {hi}{rb}")
    return float(value)


def check_int(owner: str, name: str, value: Any, lo: int, hi: int) -> int:
    """Return ``value`` if it is an integer in [lo, hi], else raise ValueError."""
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ValueError(f"{owner}.{name} = {value!r} must be an integer in [{lo}, {hi}]")
    return value


def check_choice(owner: str, name: str, value: Any, allowed: Iterable[str]) -> str:
    allowed = tuple(allowed)
    if value not in allowed:
        raise ValueError(f"{owner}.{name} = {value!r} must be one of {allowed}")
    return value


def from_mapping(cls, d: dict, owner: str):
    """Build a dataclass from a mapping, rejecting unknown keys by name."""
    import dataclasses
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(d) - names)
    if unknown:
        raise ValueError(f"{owner}: unknown key(s) {unknown}; allowed: {sorted(names)}")
    return cls(**d)
