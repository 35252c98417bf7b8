"""The validation predicates: one rule of what a number is (is_number), the others narrowing it."""
from __future__ import annotations

import math

import numpy as np
import pytest

from afrlift.validation import InvalidValue, is_int, is_number, is_real, require_number


@pytest.mark.parametrize("value", [0.5, 1, np.float32(0.5), np.float64(1.0), np.int64(1)])
def test_is_real_accepts_finite_reals_in_range(value):
    assert is_real(value, 0.0, 1.0) and is_number(value, 0.0, 1.0)


@pytest.mark.parametrize("value", [True, "0.5", None, math.nan, math.inf, -math.inf, [0.5]])
def test_is_real_rejects_bools_strings_nan_and_infinities(value):
    assert not is_real(value, -math.inf, math.inf)


def test_open_ends_exclude_the_bound_itself():
    assert not is_real(0.0, 0.0, 1.0, lo_open=True) and is_real(1e-12, 0.0, 1.0, lo_open=True)
    assert not is_real(1.0, 0.0, 1.0, hi_open=True) and is_real(1.0, 0.0, 1.0)
    assert is_number(math.inf) and not is_real(math.inf, 0.0, math.inf)


def test_is_int_takes_integers_and_numpy_integers_not_floats_or_bools():
    assert is_int(3, 0, 5) and is_int(np.int32(3), 0, 5)
    assert not is_int(3.0, 0, 5) and not is_int(True, 0, 5) and not is_int(6, 0, 5)


def test_require_number_names_the_key_the_value_and_the_range():
    with pytest.raises(InvalidValue, match=r"rl.a3c.lr must be a number in \(0.0, 1.0\], got -1"):
        require_number("rl.a3c", "lr", -1, 0.0, 1.0, lo_open=True)
