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


def is_one_of(value: Any, options) -> bool:
    """``value`` is one of ``options`` (compared with ``==``, as ``in`` does)."""
    return value in tuple(options)


def interval(lo: float, hi: float, *, lo_open: bool = False, hi_open: bool = False) -> str:
    """The range [lo, hi] as text for ``allowed``, with '(' or ')' at an open end."""
    return f"{'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}"


def require_real(owner: str, key: str, value: Any, lo: float, hi: float, *,
                 lo_open: bool = False, hi_open: bool = False) -> None:
    """Raise :class:`InvalidValue` unless ``value`` is a finite real in the range (see
    :func:`is_real`); ``allowed`` is the range itself, so the message and the check share
    their bounds."""
    require(is_real(value, lo, hi, lo_open=lo_open, hi_open=hi_open), owner, key, value,
            interval(lo, hi, lo_open=lo_open, hi_open=hi_open))


def require_int(owner: str, key: str, value: Any, lo: int, hi: int) -> None:
    """Raise :class:`InvalidValue` unless ``value`` is an integer in [lo, hi] (see :func:`is_int`)."""
    require(is_int(value, lo, hi), owner, key, value, f"an integer in [{lo}, {hi}]")


def require_one_of(owner: str, key: str, value: Any, options) -> None:
    """Raise :class:`InvalidValue` unless ``value`` is one of ``options``."""
    require(is_one_of(value, options), owner, key, value, f"one of {tuple(options)}")


def require_known_keys(owner: str, mapping, known) -> None:
    """Raise :class:`InvalidValue` naming the keys of ``mapping`` that are not in ``known``
    (a config built from a mapping rejects a misspelt key instead of ignoring it)."""
    known = sorted(known)
    unknown = sorted(set(mapping) - set(known))
    require(not unknown, owner, ", ".join(map(str, unknown)), [mapping[k] for k in unknown],
            f"known keys only (unknown key(s) {unknown}); the keys are {known}")
