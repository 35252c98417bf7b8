"""Arguments crossing the C ABI: checked (shape, dtype, finiteness, the core's integer widths)
and copied into the contiguous buffers the core reads.

These checks are the DEM boundary's own, not a config's: each converts as it checks (a Python
or numpy scalar to the C double or int32 the call takes, a nested list to a C-contiguous
float64 or int32 array), and its message has the core's wording (``name = value is invalid:
...``), so a caller sees one form whether Python or the core refused the value. Configs use
:mod:`afrlift.validation`.
"""
from __future__ import annotations

import numbers
from typing import Optional

import numpy as np

from afrlift.dem._library import ffi


def reject_bools(value, name: str) -> None:
    """Booleans are no coordinates: [True, False, True] would silently become (1, 0, 1)."""
    raw = np.asarray(value, dtype=object) if isinstance(value, (list, tuple)) else np.asarray(value)
    if raw.dtype == bool or (raw.dtype == object and any(
            isinstance(v, (bool, np.bool_)) for v in raw.ravel())):
        raise ValueError(f"{name} must be numbers, got booleans: {value!r}")


def as_vec3(value, name: str) -> np.ndarray:
    reject_bools(value, name)
    a = np.asarray(value, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{name} must have 3 components, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    return np.ascontiguousarray(a)


def as_rows3(value, name: str, n: Optional[int] = None) -> np.ndarray:
    reject_bools(value, name)
    a = np.asarray(value, dtype=float)
    if a.ndim == 1 and a.shape[0] == 3 and n in (None, 1):
        a = a.reshape(1, 3)
    if a.ndim != 2 or a.shape[1] != 3 or (n is not None and a.shape[0] != n):
        want = f"({n}, 3)" if n is not None else "(N, 3)"
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = int(np.argwhere(~np.isfinite(a))[0][0])
        raise ValueError(f"{name}[{bad}] is not finite: {a[bad].tolist()}")
    return np.ascontiguousarray(a)


def as_per_particle(value, name: str, n: int, dtype) -> np.ndarray:
    a = np.asarray(value)
    if a.ndim == 0:
        a = np.full(n, a)
    if a.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got {a.shape}")
    if dtype is float:
        a = a.astype(float)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be finite")
    else:
        if not np.issubdtype(a.dtype, np.integer):
            raise ValueError(f"{name} must be integers, got dtype {a.dtype}")
        if np.any(a > np.iinfo(np.int32).max) or np.any(a < np.iinfo(np.int32).min):
            raise ValueError(f"{name} must fit in 32-bit integers")
        a = a.astype(np.int32)
    return np.ascontiguousarray(a)


def as_real(value, name: str) -> float:
    """A real number (Python or numpy scalar, not a bool) as a float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} = {value!r} is invalid: must be a real number, got "
                         f"{type(value).__name__}")
    return float(value)


def as_integer(value, name: str) -> int:
    """An integer (Python or numpy scalar, not a bool) as an int."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} = {value!r} is invalid: must be an integer, got "
                         f"{type(value).__name__}")
    return int(value)


def as_int32(value, name: str) -> int:
    v = as_integer(value, name)
    if not -2 ** 31 <= v < 2 ** 31:
        raise ValueError(f"{name} = {v} is invalid: must fit in a 32-bit integer")
    return v


def as_uint64(value, name: str) -> int:
    v = as_integer(value, name)
    if not 0 <= v < 2 ** 64:
        raise ValueError(f"{name} = {v} is invalid: must be an integer in 0..2^64-1")
    return v


# ffi.from_buffer keeps the array alive for as long as the pointer is used, so a temporary
# array passed straight into a call cannot be freed under the core's feet.
def double_ptr(a: Optional[np.ndarray]):
    return ffi.NULL if a is None else ffi.from_buffer("double[]", np.ascontiguousarray(a, dtype=np.float64))


def int_ptr(a: Optional[np.ndarray]):
    return ffi.NULL if a is None else ffi.from_buffer("int[]", np.ascontiguousarray(a, dtype=np.int32))


def int64_ptr(a: Optional[np.ndarray]):
    return ffi.NULL if a is None else ffi.from_buffer("int64_t[]", np.ascontiguousarray(a, dtype=np.int64))


def domain_box(domain) -> tuple[np.ndarray, np.ndarray]:
    """``domain`` = (lo, hi) as two finite 3-vectors."""
    try:
        lo, hi = domain
    except (TypeError, ValueError):
        raise ValueError(f"domain must be a pair (lo, hi) of 3-vectors, got {domain!r}") from None
    return as_vec3(lo, "domain lo"), as_vec3(hi, "domain hi")


def periodic_flags(periodic) -> np.ndarray:
    """Three periodic flags as the core's int32 0/1."""
    try:
        per = np.ascontiguousarray([int(bool(p)) for p in periodic], dtype=np.int32)
    except TypeError:
        raise ValueError(f"periodic must have 3 entries, got {periodic!r}") from None
    if per.shape != (3,):
        raise ValueError(f"periodic must have 3 entries, got {periodic!r}")
    return per


def pair_overrides(restitution, friction, rolling_friction, cohesion) -> tuple[float, ...]:
    """The four pair coefficients of ``dem_set_pair``, each checked; None (keep the mixed
    value) becomes the core's -1."""
    checks = {"restitution": (restitution, lambda v: 0 < v <= 1, "in (0, 1]"),
              "friction": (friction, lambda v: v >= 0, ">= 0"),
              "rolling_friction": (rolling_friction, lambda v: v >= 0, ">= 0"),
              "cohesion": (cohesion, lambda v: v >= 0, ">= 0")}
    for name, (value, ok, allowed) in checks.items():
        if value is not None and (not np.isfinite(as_real(value, name)) or not ok(value)):
            raise ValueError(f"set_pair {name} = {value!r} is invalid: must be {allowed}")
    return tuple(-1.0 if v is None else float(v) for v in (restitution, friction, rolling_friction, cohesion))
