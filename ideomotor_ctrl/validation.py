"""Parameter checks shared by every constructor: each error names the parameter, the value and
what is allowed; and :func:`all_finite`, the finiteness test of the per-tick loops.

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
import os
from collections.abc import Sequence

import numpy as np

_F64 = np.dtype(float)


def all_finite(*arrays) -> bool:
    """Whether every entry of each of ``arrays`` is finite, exactly, and quickly for float
    vectors: a NaN or an infinity makes the running sum of their entries non-finite, so that
    test decides when it passes; ``np.isfinite`` when it does not (an overflow of finite
    entries included, without a warning) or an array is of another kind.

    Examples
    --------
    >>> import numpy as np
    >>> all_finite(np.array([1.0, 2.0])), all_finite(np.array([1.0, np.nan]))
    (True, False)
    >>> all_finite(np.array([1e308, 1e308]))  # the sum overflows: the exact test decides
    True
    >>> all_finite(np.array([1.0]), np.array([np.inf])), all_finite(np.zeros(2), np.ones(3))
    (False, True)
    """
    total = 0.0
    for a in arrays:
        if type(a) is not np.ndarray or a.dtype != _F64 or a.ndim != 1:
            break
        total = sum(a.tolist(), total)
    else:
        if total - total == 0.0:  # finite: inf - inf and NaN - NaN are NaN
            return True
    return all(bool(np.isfinite(a).all()) for a in arrays)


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
    infinite one) inside the given interval; a string or a boolean is refused."""
    if isinstance(value, str | bytes):
        raise ValueError(f"{name}={value!r} is not a real number (a string: give a number)")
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
    return v + 0.0  # -0.0 as 0.0: numpy refuses a scale of -0.0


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


def check_bool(name: str, value) -> bool:
    """Return ``value`` if it is a boolean (``bool`` or ``numpy.bool_``); anything else,
    strings such as ``"False"`` and the integers 0 and 1 included, is a ``TypeError``.

    Examples
    --------
    >>> check_bool("learn", False)
    False
    >>> check_bool("learn", "False")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    TypeError: learn='False' is not a boolean: allowed True or False ...
    """
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise TypeError(f"{name}={value!r} is not a boolean: allowed True or False (true or false "
                    "in TOML and on the command line)")


def check_indices(name: str, value, *, size: int | None = None) -> tuple[int, ...]:
    """Return ``value`` as a tuple of distinct integers in ``[0, size)`` (``size`` None: any
    non-negative); floats, booleans and strings are a ``TypeError``.

    Examples
    --------
    >>> check_indices("controlled", [0, 2], size=3)
    (0, 2)
    >>> check_indices("controlled", [0.7])
    Traceback (most recent call last):
    ...
    TypeError: controlled=[0.7] must hold integers only: got 0.7
    """
    if isinstance(value, str | bytes) or not hasattr(value, "__iter__"):
        raise TypeError(f"{name}={value!r} must be a sequence of integers")
    items = list(value)
    for i in items:
        if isinstance(i, bool | np.bool_) or not isinstance(i, int | np.integer):
            raise TypeError(f"{name}={value!r} must hold integers only: got {i!r}")
    out = tuple(int(i) for i in items)
    high = "" if size is None else f", {size - 1}"
    if len(set(out)) != len(out) or any(i < 0 or (size is not None and i >= size) for i in out):
        raise ValueError(f"{name}={value!r} must be distinct indices in [0{high}]")
    return out


def parse_bool_text(text: str) -> bool | str:
    """``true``/``false`` (any case, as typed on a command line) as booleans; other text
    unchanged.

    Examples
    --------
    >>> parse_bool_text("False"), parse_bool_text("TRUE"), parse_bool_text("0.7")
    (False, True, '0.7')
    """
    low = text.strip().lower()
    return {"true": True, "false": False}.get(low, text)


def check_choice(name: str, value: str, choices: Sequence[str]) -> str:
    """Return ``value`` if it is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name}={value!r} is not allowed: choose one of {list(choices)}")
    return value


def check_array(
    name: str, value, shape: tuple[int, ...] | None = None, *, allow_inf: bool = False
) -> np.ndarray:
    """Return ``value`` as a float64 array of the given shape with finite entries (strings
    refused)."""
    if isinstance(value, str | bytes):
        raise ValueError(f"{name} is not a numeric array: {value!r}")
    if np.asarray(value).dtype.kind in "USV":
        raise ValueError(f"{name} is not a numeric array (it holds text): {value!r}")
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


def check_vector(value, size: int, name: str, who: str = "", meaning: str = "") -> np.ndarray:
    """``value`` as a float vector of ``size`` entries, for a controller's ``step(y, r)``:
    ``value`` itself when it is one already (one type and shape comparison a tick), else
    converted; a ``ValueError`` naming ``who``, ``name``, the size given and ``size`` (with
    ``meaning``, what the entries are) when it holds another number of entries.

    Examples
    --------
    >>> import numpy as np
    >>> check_vector([0.5], 1, "y", "IDRNN")
    array([0.5])
    >>> check_vector(np.array([1.0, 2.0]), 1, "y", "IDRNN", "one per plant output")
    Traceback (most recent call last):
    ...
    ValueError: IDRNN got y=array([1., 2.]) of 2 entries: expected 1 (one per plant output)
    """
    if type(value) is np.ndarray and value.dtype == _F64 and value.shape == (size,):
        return value
    who = f"{who} got " if who else ""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{who}{name}={value!r:.80}, which is not numbers: expected {size} "
                         "real numbers") from None
    if arr.size != size:
        tail = f" ({meaning})" if meaning else ""
        raise ValueError(f"{who}{name}={value!r:.80} of {arr.size} "
                         f"entries: expected {size}{tail}")
    return arr.reshape(size)


#: What every plant of the package has (:class:`~ideomotor_ctrl.plants.base.Plant`): what a
#: controller built for a plant, or a run, reads of it.
PLANT_ATTRIBUTES = ("update", "output", "scaling", "x0", "n_x", "n_u", "n_y", "dt")


def check_plant(name: str, value) -> None:
    """Raise a ``TypeError`` naming ``name`` when ``value`` lacks one of
    :data:`PLANT_ATTRIBUTES` (it is not a plant of the package).

    Examples
    --------
    >>> check_plant("plant", "first-order-lag")
    Traceback (most recent call last):
    ...
    TypeError: plant='first-order-lag' is not a plant of the package (it has no 'update'): \
make one with ideomotor_ctrl.plants.make(name) or ideomotor_ctrl.plants.from_iosystem(sys)
    """
    missing = [a for a in PLANT_ATTRIBUTES if not hasattr(value, a)]
    if missing:
        raise TypeError(f"{name}={value!r} is not a plant of the package (it has no "
                        f"{missing[0]!r}): make one with ideomotor_ctrl.plants.make(name) or "
                        "ideomotor_ctrl.plants.from_iosystem(sys)")


def available_memory() -> int:
    """Bytes of memory available now (Linux ``MemAvailable``, else the physical memory).

    Examples
    --------
    >>> available_memory() > 0
    True
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - no sysconf
        return 2**63


def check_fits_in_memory(name: str, value, nbytes: int, *, advice: str = "") -> None:
    """Raise a ``ValueError`` naming ``name=value`` when ``nbytes`` exceed the memory
    available (:func:`available_memory`), before anything is allocated.

    Examples
    --------
    >>> check_fits_in_memory("steps", 10**12, 8 * 3 * 10**12)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: steps=1000000000000 needs at least 2.24e+04 GiB, more than the ... available
    """
    have = available_memory()
    if nbytes > have:
        tail = f": {advice}" if advice else ""
        raise ValueError(f"{name}={value!r} needs at least {nbytes / 2**30:.3g} GiB, more than "
                         f"the {have / 2**30:.3g} GiB available{tail}")
