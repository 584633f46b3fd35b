"""Tracking metrics of a run: MAE over a window, the paper's sliding L1 index, the worst window
(a burst), IAE, ISE, control effort, time to converge, whether the output is running away.
Numpy only; every function takes arrays of shape ``(ticks, n)`` or ``(ticks,)``.

Where the paper says "L1 error over the last 100 time steps" it does not say whether it means a
sum or a mean; the package reports the mean absolute error and says so.

Examples
--------
>>> import numpy as np
>>> y, r = np.zeros(10), np.ones(10)
>>> mae(y, r, last=5)
1.0
>>> sliding_l1(np.arange(6.0), np.arange(6.0) + 1, window=2, delay=1).tolist()
[0.0, 0.0, 0.0, 0.0]
"""

from __future__ import annotations

import numpy as np


def _err(y, r, delay: int = 0) -> np.ndarray:
    y = np.asarray(y, dtype=float)
    r = np.asarray(r, dtype=float)
    if y.shape != r.shape:
        raise ValueError(f"y has shape {y.shape} and r {r.shape}: they must match")
    if delay < 0:
        raise ValueError(f"delay={delay} must be >= 0")
    if delay:
        return r[: len(r) - delay] - y[delay:]
    return r - y


def mae(y, r, *, last: int | None = None, start: int = 0, delay: int = 0) -> float:
    """Mean ``|r[k] - y[k + delay]|`` over ticks ``start ..`` (or the ``last`` ones)."""
    e = np.abs(_err(y, r, delay))
    e = e[-last:] if last else e[start:]
    if e.size == 0:
        raise ValueError("mae over an empty window: the run is shorter than the window")
    return float(e.mean())


def sliding_l1(y, r, *, window: int = 900, delay: int = 0) -> np.ndarray:
    """The paper's performance index: mean ``|r[k] - y[k + delay]|`` over a sliding window.

    Element ``i`` covers reference ticks ``i .. i + window - 1`` (so it is known at tick
    ``i + window - 1 + delay``).  The paper says "L1 distance"; we report the mean so that
    the index is in the units of ``y``.
    """
    e = np.abs(_err(y, r, delay))
    e = e.reshape(len(e), -1).mean(axis=1)
    if len(e) < window:
        return np.zeros(0)
    c = np.concatenate([[0.0], np.cumsum(e)])
    return (c[window:] - c[:-window]) / window


def worst_window(y, r, *, window: int = 100, start: int = 0, delay: int = 0) -> float:
    """The largest mean ``|r[k] - y[k + delay]|`` over ``window`` consecutive ticks beginning at
    ``start`` or later: a burst that the error at the end of a run does not show.

    Examples
    --------
    >>> import numpy as np
    >>> e = np.zeros(12)
    >>> e[6:8] = 3.0  # a burst of two ticks
    >>> worst_window(e, np.zeros(12), window=4, start=2), worst_window(e, 0 * e, window=4, start=8)
    (1.5, 0.0)
    """
    idx = sliding_l1(y, r, window=window, delay=delay)[start:]
    if idx.size == 0:
        raise ValueError(f"worst_window: no window of {window} ticks begins at start={start} "
                         "or later: the run is too short")
    return float(idx.max())


def count_bursts(errors, worst, *, threshold: float, factor: float = 10.0) -> tuple[int, int]:
    """Of the runs whose final ``errors`` are below ``threshold``, how many have a ``worst``
    window (:func:`worst_window`) above ``factor * threshold``, and how many such runs there are.

    Examples
    --------
    >>> count_bursts([0.001, 0.002, 0.5], [0.5, 0.02, 0.9], threshold=0.01)
    (1, 2)
    """
    ended = np.asarray(errors, dtype=float) < threshold
    burst = ended & (np.asarray(worst, dtype=float) > factor * threshold)
    return int(burst.sum()), int(ended.sum())


def iae(y, r, *, dt: float = 1.0) -> float:
    """Integral of the absolute error, ``dt * sum |r - y|``."""
    return float(dt * np.abs(_err(y, r)).sum())


def ise(y, r, *, dt: float = 1.0) -> float:
    """Integral of the squared error, ``dt * sum (r - y)^2``."""
    return float(dt * np.square(_err(y, r)).sum())


def control_effort(u) -> dict[str, float]:
    """Mean square action and mean absolute action change (total variation per tick)."""
    u = np.asarray(u, dtype=float).reshape(len(u), -1)
    du = np.abs(np.diff(u, axis=0)).sum(axis=1) if len(u) > 1 else np.zeros(1)
    return {"mean_square": float(np.mean(u * u)), "mean_abs_change": float(du.mean())}


def time_to_converge(y, r, *, tol: float, window: int = 100, delay: int = 0) -> int | None:
    """First tick from which the ``window``-tick mean absolute error stays below ``tol`` to the
    end of the run (``None`` if it never does)."""
    idx = sliding_l1(y, r, window=window, delay=delay)
    if idx.size == 0 or idx[-1] >= tol:
        return None
    above = np.nonzero(idx >= tol)[0]
    return int(above[-1] + 1) if above.size else 0


def running_away(y, r, *, window: int = 250, windows: int = 4, factor: float = 10.0) -> bool:
    """Whether the output is running away at the end of the run: over each of the last
    ``windows`` windows of ``window`` ticks, the largest ``|y|`` exceeds ``factor`` times the
    reference's largest ``|r|`` and grows from one window to the next.

    A loop whose output grows without bound (as on an integrating plant whose actions cannot
    hold it) is caught long before ``|y|`` reaches a fixed divergence threshold; a burst that
    has peaked and is recovering is not (it does not grow to the end), and neither is a loop
    stuck in a bounded limit cycle (it does not grow).  ``False`` for a run shorter than
    ``window * windows`` ticks.

    Examples
    --------
    >>> import numpy as np
    >>> k = np.arange(3000.0)
    >>> running_away(0.5 * k, np.sin(k)), running_away(np.sin(k), np.sin(k))
    (True, False)
    """
    y = np.abs(np.asarray(y, dtype=float)).reshape(len(y), -1).max(axis=1)
    if len(y) < window * windows:
        return False
    peaks = y[len(y) - window * windows :].reshape(windows, window).max(axis=1)
    bound = factor * float(np.abs(np.asarray(r, dtype=float)).max())
    return bool(np.all(peaks > bound) and np.all(np.diff(peaks) > 0.0))
