"""Parameter checks shared by every constructor: each error names the parameter, the value and
what is allowed.

Examples
--------
>>> from ideomotor_ctrl.validation import check_real
>>> check_real("lambda_p", 0.99, low=0.0, high=1.0, low_open=True)
0.99
>>> check_real("lambda_p", 1.5, low=0.0, high=1.0)
Traceback (most recent call last):
...
ValueError: lambda_p=1.5 is out of range: allowed [0.0, 1.0]
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def check_real(
    name: str,
    value: float,
    *,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
    allow_inf: bool = False,
) -> float:
    """Return ``value`` as a float if it is a finite real (or, with ``allow_inf``, an
    infinite one) inside the given interval."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r} is not a real number") from None
    if isinstance(value, bool) or math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ValueError(f"{name}={value!r} is not a {'' if allow_inf else 'finite '}real number")
    bad_low = v <= low if low_open else v < low
    bad_high = v >= high if high_open else v > high
    if bad_low or bad_high:
        lb = "(" if low_open else "["
        hb = ")" if high_open else "]"
        raise ValueError(f"{name}={value!r} is out of range: allowed {lb}{low}, {high}{hb}")
    return v


def check_int(name: str, value: int, *, low: int | None = None, high: int | None = None) -> int:
    """Return ``value`` as an int if it is an integer inside ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}={value!r} is not an integer")
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        lo = "-inf" if low is None else low
        hi = "inf" if high is None else high
        raise ValueError(f"{name}={value!r} is out of range: allowed integers in [{lo}, {hi}]")
    return v


def check_choice(name: str, value: str, choices: Sequence[str]) -> str:
    """Return ``value`` if it is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name}={value!r} is not allowed: choose one of {list(choices)}")
    return value


def check_array(
    name: str, value, shape: tuple[int, ...] | None = None, *, allow_inf: bool = False
) -> np.ndarray:
    """Return ``value`` as a float64 array of the given shape with finite entries."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} is not a numeric array: {value!r}") from None
    if shape is not None and arr.shape != tuple(shape):
        raise ValueError(f"{name} has shape {arr.shape}: expected {tuple(shape)}")
    bad = np.isnan(arr) if allow_inf else ~np.isfinite(arr)
    if bad.any():
        raise ValueError(f"{name} has non-finite entries: {arr[bad][:3]} ...")
    return arr
