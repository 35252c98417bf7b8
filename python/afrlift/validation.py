"""One validation helper for configs: a rejected value names its owner, key, value and what
is allowed.

:class:`InvalidValue` is a ``ValueError`` that keeps those four parts apart, so an application
that knows where a config came from (the Hydra app knows ``vision.data``) can name the value by
its own path; :func:`require` raises it when a condition fails. Configs call it from their
``__post_init__``, one line per checked field.

A rejection reads ``'owner.key' = value is not allowed; allowed: ...``, or, raised with
``sentence=True``, ``owner.key must be ..., got value`` (the form of the vision package's
checks); both carry the same four parts and :meth:`InvalidValue.under` keeps the form.
:func:`require_number`, :func:`require_choice`, :func:`require_pair` and
:func:`require_known_keys` are ``require`` with the predicate and the description of what is
allowed written once.
"""
from __future__ import annotations

import math
from typing import Any


class InvalidValue(ValueError):
    """``owner.key = value`` is not allowed; ``allowed`` says what is."""

    def __init__(self, owner: str, key: str, value: Any, allowed: str, *, sentence: bool = False) -> None:
        self.owner, self.key, self.value, self.allowed = owner, key, value, allowed
        self.sentence = sentence
        super().__init__(f"{self.path} must be {allowed}, got {value!r}" if sentence
                         else f"'{self.path}' = {value!r} is not allowed; allowed: {allowed}")

    @property
    def path(self) -> str:
        return f"{self.owner}.{self.key}" if self.owner else self.key

    def under(self, owner: str) -> "InvalidValue":
        """The same rejection named from ``owner`` (a config path such as ``vision.data``)."""
        return InvalidValue(owner, self.key, self.value, self.allowed, sentence=self.sentence)


def require(ok: bool, owner: str, key: str, value: Any, allowed: str, *, sentence: bool = False) -> None:
    """Raise :class:`InvalidValue` unless ``ok``."""
    if not ok:
        raise InvalidValue(owner, key, value, allowed, sentence=sentence)


def is_int(value: Any, lo: int, hi: int) -> bool:
    """``value`` is an integer (not a bool; numpy integers count) in [lo, hi]."""
    return is_number(value, lo, hi, integer=True)


def is_real(value: Any, lo: float, hi: float, *, lo_open: bool = False, hi_open: bool = False) -> bool:
    """``value`` is a finite :func:`is_number` in the range, open at the ends asked for."""
    return is_number(value, lo, hi, lo_open=lo_open, hi_open=hi_open) and math.isfinite(value)


PATH_NAME_RULE = ("a name of letters, digits, '_', '-' and '.' that starts with a letter or digit "
                  "(it becomes a folder name: no '/', no '..')")


def is_path_name(value: Any) -> bool:
    """True for a string that is safe as one folder name (:data:`PATH_NAME_RULE`)."""
    import re
    return isinstance(value, str) and re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,127}", value) is not None \
        and ".." not in value


def interval(lo: float | None, hi: float | None, *, lo_open: bool = False, hi_open: bool = False) -> str:
    """``[lo, hi]`` as text, ``(`` / ``)`` at open ends, -inf / inf for a missing bound."""
    lo_s = "-inf" if lo is None else repr(lo)
    hi_s = "inf" if hi is None else repr(hi)
    return f"{'(' if lo_open else '['}{lo_s}, {hi_s}{')' if hi_open else ']'}"


def is_number(value: Any, lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
              hi_open: bool = False, integer: bool = False) -> bool:
    """``value`` is a real number, an integral one if ``integer`` (numpy scalars count; bools,
    strings and NaN do not), in the range (None: unbounded on that side)."""
    import numbers
    kind = numbers.Integral if integer else numbers.Real
    if isinstance(value, bool) or not isinstance(value, kind) or value != value:
        return False
    if lo is not None and (value < lo or (lo_open and value == lo)):
        return False
    return hi is None or not (value > hi or (hi_open and value == hi))


def require_number(owner: str, key: str, value: Any, lo: float | None = None, hi: float | None = None, *,
                   lo_open: bool = False, hi_open: bool = False, integer: bool = False,
                   sentence: bool = True) -> None:
    """:func:`require` that ``value`` :func:`is_number` in the range (``key must be a number in
    [lo, hi], got value``; ``sentence=False``: the ``'key' = value is not allowed`` form)."""
    kind = "an integer" if integer else "a number"
    require(is_number(value, lo, hi, lo_open=lo_open, hi_open=hi_open, integer=integer), owner, key,
            value, f"{kind} in {interval(lo, hi, lo_open=lo_open, hi_open=hi_open)}", sentence=sentence)


def require_choice(owner: str, key: str, value: Any, allowed, *, sentence: bool = True) -> None:
    """:func:`require` that ``value`` is one of ``allowed`` (``key must be one of (...), got value``)."""
    allowed = tuple(allowed)
    require(value in allowed, owner, key, value, f"one of {allowed!r}", sentence=sentence)


def require_pair(owner: str, key: str, value: Any, lo: float | None = None, hi: float | None = None) -> None:
    """:func:`require` that ``value`` is a pair (low, high) of numbers with lo <= low <= high <= hi."""
    try:
        low, high = value
    except (TypeError, ValueError):
        low = high = None
    require(is_number(low) and is_number(high), owner, key, value, "a pair (low, high) of numbers",
            sentence=True)
    require(low <= high, owner, key, value, "a pair with low <= high", sentence=True)
    require_number(owner, f"{key}[0]", low, lo, hi)
    require_number(owner, f"{key}[1]", high, lo, hi)


def require_known_keys(owner: str, mapping, known) -> None:
    """Raise :class:`InvalidValue` naming the keys of ``mapping`` that are not in ``known``
    (a config built from a mapping rejects a misspelt key instead of ignoring it)."""
    known = sorted(known)
    unknown = sorted(set(mapping) - set(known))
    require(not unknown, owner, ", ".join(map(str, unknown)), [mapping[k] for k in unknown],
            f"known keys only (unknown key(s) {unknown}); the keys are {known}")
