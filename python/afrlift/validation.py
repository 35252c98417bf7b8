"""One validation helper for configs: a rejected value names its owner, key, value and what
is allowed.

:class:`InvalidValue` is a ``ValueError`` that keeps those four parts apart, so an application
that knows where a config came from (the Hydra app knows ``vision.data``) can name the value by
its own path; :func:`require` raises it when a condition fails. Configs call it from their
``__post_init__``, one line per checked field.
"""
from __future__ import annotations

import math
from typing import Any


class InvalidValue(ValueError):
    """``owner.key = value`` is not allowed; ``allowed`` says what is."""

    def __init__(self, owner: str, key: str, value: Any, allowed: str) -> None:
        self.owner, self.key, self.value, self.allowed = owner, key, value, allowed
        super().__init__(f"'{self.path}' = {value!r} is not allowed; allowed: {allowed}")

    @property
    def path(self) -> str:
        return f"{self.owner}.{self.key}" if self.owner else self.key

    def under(self, owner: str) -> "InvalidValue":
        """The same rejection named from ``owner`` (a config path such as ``vision.data``)."""
        return InvalidValue(owner, self.key, self.value, self.allowed)


def require(ok: bool, owner: str, key: str, value: Any, allowed: str) -> None:
    """Raise :class:`InvalidValue` unless ``ok``."""
    if not ok:
        raise InvalidValue(owner, key, value, allowed)


def is_int(value: Any, lo: int, hi: int) -> bool:
    """``value`` is an integer (not a bool) in [lo, hi]."""
    return isinstance(value, int) and not isinstance(value, bool) and lo <= value <= hi


def is_real(value: Any, lo: float, hi: float, *, lo_open: bool = False, hi_open: bool = False) -> bool:
    """``value`` is a finite real (not a bool) in the range, open at the ends asked for."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return False
    return (value > lo if lo_open else value >= lo) and (value < hi if hi_open else value <= hi)


PATH_NAME_RULE = ("a name of letters, digits, '_', '-' and '.' that starts with a letter or digit "
                  "(it becomes a folder name: no '/', no '..')")


def is_path_name(value: Any) -> bool:
    """True for a string that is safe as one folder name (:data:`PATH_NAME_RULE`)."""
    import re
    return isinstance(value, str) and re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,127}", value) is not None \
        and ".." not in value
