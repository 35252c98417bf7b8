"""Argument checks that raise ValueError naming the parameter, the value and what is allowed."""
from __future__ import annotations

from typing import Any, Iterable


def check_range(name: str, value: Any, lo: float | None = None, hi: float | None = None, *,
                lo_open: bool = False, hi_open: bool = False, integer: bool = False) -> None:
    """Raise ValueError unless ``lo <= value <= hi`` (open ends where asked) and, if
    ``integer``, value is an int. The message names ``name``, ``value`` and the range."""
    lo_s = "-inf" if lo is None else repr(lo)
    hi_s = "inf" if hi is None else repr(hi)
    allowed = f"{'(' if lo_open else '['}{lo_s}, {hi_s}{')' if hi_open else ']'}"
    kind = "an integer" if integer else "a number"
    try:
        is_bool = isinstance(value, bool)
        ok_type = (not is_bool) and (float(value) == int(value) if integer else True)
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be {kind} in {allowed}, got {value!r}") from None
    if not ok_type or v != v:
        raise ValueError(f"{name} must be {kind} in {allowed}, got {value!r}")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise ValueError(f"{name} must be {kind} in {allowed}, got {value!r}")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise ValueError(f"{name} must be {kind} in {allowed}, got {value!r}")


def check_choice(name: str, value: Any, allowed: Iterable[Any]) -> None:
    """Raise ValueError unless ``value`` is one of ``allowed``."""
    allowed = tuple(allowed)
    if value not in allowed:
        raise ValueError(f"{name} must be one of {allowed!r}, got {value!r}")


def check_interval(name: str, value: Any, lo: float | None = None, hi: float | None = None) -> None:
    """Raise ValueError unless ``value`` is a pair (a, b) with lo <= a <= b <= hi."""
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high), got {value!r}") from None
    if a > b:
        raise ValueError(f"{name} must have low <= high, got {value!r}")
    check_range(f"{name}[0]", a, lo, hi)
    check_range(f"{name}[1]", b, lo, hi)
