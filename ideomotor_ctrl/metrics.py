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

from .validation import check_int, check_real


def _check_dt(dt) -> None:
    check_real("dt", dt, low=0.0, low_open=True)


def _check_band(low, high) -> None:
    check_real("low", low, allow_inf=True)
    check_real("high", high, allow_inf=True)
    if not low <= high:
        raise ValueError(f"low={low} and high={high}: need low <= high")


def _rows(name: str, x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim == 0 or len(x) == 0:
        raise ValueError(f"{name} has no ticks (shape {x.shape}): give at least one")
    return x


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
    """Mean ``|r[k] - y[k + delay]|`` over ticks ``start ..`` (or the ``last`` ones, ``1`` to
    as many as there are)."""
    e = np.abs(_err(y, r, delay))
    if last is not None:
        last = check_int("last", last, low=1)
        if last > len(e):
            raise ValueError(f"last={last} is longer than the {len(e)} ticks of errors (the "
                             f"run's, less delay={delay}): allowed 1 to {len(e)}, or None for "
                             "the whole run")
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
    check_int("window", window, low=1)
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
    check_int("start", start, low=0)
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
    check_real("threshold", threshold, low=0.0, low_open=True)
    check_real("factor", factor, low=0.0, low_open=True)
    ended = np.asarray(errors, dtype=float) < threshold
    burst = ended & (np.asarray(worst, dtype=float) > factor * threshold)
    return int(burst.sum()), int(ended.sum())


def iae(y, r, *, dt: float = 1.0) -> float:
    """Integral of the absolute error, ``dt * sum |r - y|``."""
    _check_dt(dt)
    return float(dt * np.abs(_err(y, r)).sum())


def ise(y, r, *, dt: float = 1.0) -> float:
    """Integral of the squared error, ``dt * sum (r - y)^2``."""
    _check_dt(dt)
    return float(dt * np.square(_err(y, r)).sum())


def control_effort(u) -> dict[str, float]:
    """Mean square action and mean absolute action change (total variation per tick)."""
    u = _rows("u", u)
    u = u.reshape(len(u), -1)
    du = np.abs(np.diff(u, axis=0)).sum(axis=1) if len(u) > 1 else np.zeros(1)
    return {"mean_square": float(np.mean(u * u)), "mean_abs_change": float(du.mean())}


def time_to_converge(y, r, *, tol: float, window: int = 100, delay: int = 0) -> int | None:
    """First tick from which the ``window``-tick mean absolute error stays below ``tol`` to the
    end of the run (``None`` if it never does)."""
    check_real("tol", tol, low=0.0)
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
    check_int("window", window, low=1)
    check_int("windows", windows, low=1)
    check_real("factor", factor, low=0.0)
    y = np.abs(np.asarray(y, dtype=float)).reshape(len(y), -1).max(axis=1)
    if len(y) < window * windows:
        return False
    peaks = y[len(y) - window * windows :].reshape(windows, window).max(axis=1)
    bound = factor * float(np.abs(np.asarray(r, dtype=float)).max())
    return bool(np.all(peaks > bound) and np.all(np.diff(peaks) > 0.0))


# --- metrics a control engineer reads (ordinary control tasks) ---------------------------------
def _abs_err(y, r) -> np.ndarray:
    e = np.abs(_err(y, r))
    return e.reshape(len(e), -1).max(axis=1)


def _channel(x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    return x.reshape(len(x), -1)[:, 0]


def _columns(x) -> np.ndarray:
    """``x`` as ``(ticks, channels)``: each controlled output (or action) a column."""
    x = np.asarray(x, dtype=float)
    return x.reshape(len(x), -1)


def set_point_steps(r, *, tol: float = 1e-9) -> list[tuple[int, int, float, float]]:
    """The set-point steps of a piecewise-constant reference (first channel): for each tick
    ``k`` at which ``r`` changes by more than ``tol``, ``(k, end, before, after)`` with ``end``
    the tick of the next change (or the run's length).

    Examples
    --------
    >>> set_point_steps([0, 0, 1, 1, 1, -1, -1])
    [(2, 5, 0.0, 1.0), (5, 7, 1.0, -1.0)]
    """
    r = _channel(r)
    at = np.flatnonzero(np.abs(np.diff(r)) > tol) + 1
    ends = [*at[1:], len(r)] if at.size else []
    return [(int(k), int(e), float(r[k - 1]), float(r[k])) for k, e in zip(at, ends, strict=True)]


def iae_after(y, r, *, start: int = 0, dt: float = 1.0) -> float:
    """Integral of the absolute error from tick ``start`` on (after learning), ``dt`` the tick
    in seconds: ``dt * sum_{k >= start} |r[k] - y[k]|``.

    Examples
    --------
    >>> iae_after([0.0, 0.0, 0.5], [1.0, 1.0, 1.0], start=1, dt=0.1)
    0.15
    """
    check_int("start", start, low=0)
    _check_dt(dt)
    e = np.abs(_err(y, r))[start:]
    if e.size == 0:
        raise ValueError(f"start={start} is past the run's {len(np.asarray(y))} ticks")
    return round(float(dt * e.sum()), 12)


def overshoot(y, r, *, start: int = 0) -> float:
    """The largest overshoot of the set-point steps beginning at tick ``start`` or later, as a
    fraction of each step's size: ``max (y - after) sign(after - before) / |after - before|``
    over each step's ticks, 0 when the output never passes the new set point; ``nan`` when no
    step begins there.  Several channels (columns): the largest over the steps of each
    channel's reference, each output against its own.

    Examples
    --------
    >>> r = np.array([0.0, 1, 1, 1, 1])
    >>> overshoot(np.array([0.0, 0.5, 1.2, 1.1, 1.0]), r)
    0.2
    """
    check_int("start", start, low=0)
    Y, R = _columns(y), _columns(r)
    worst = np.nan
    for j in range(R.shape[1]):
        y = Y[:, j]
        for k, end, before, after in set_point_steps(R[:, j]):
            if k < start:
                continue
            size = after - before
            over = max(float(np.max((y[k:end] - after) * np.sign(size))) / abs(size), 0.0)
            worst = over if np.isnan(worst) else max(worst, over)
    return round(float(worst), 12)


def settling_time(y, r, *, band: float = 0.02, start: int = 0, dt: float = 1.0) -> float:
    """The longest settling time of the set-point steps beginning at tick ``start`` or later:
    for each step, the time (s, ``dt`` a tick) from the step to the first tick after which
    ``|y - after|`` stays within ``band * |after - before|`` up to the next step; ``inf`` when a
    step does not settle before the next, ``nan`` when no step begins there.  Several channels
    (columns): the longest over the steps of each channel's reference.

    Examples
    --------
    >>> r = np.array([0.0, 1, 1, 1, 1, 1])
    >>> settling_time(np.array([0.0, 0.5, 0.9, 0.99, 1.0, 1.0]), r, band=0.02)
    2.0
    """
    check_real("band", band, low=0.0)
    check_int("start", start, low=0)
    _check_dt(dt)
    Y, R = _columns(y), _columns(r)
    worst = np.nan
    for j in range(R.shape[1]):
        y = Y[:, j]
        for k, end, before, after in set_point_steps(R[:, j]):
            if k < start:
                continue
            outside = np.flatnonzero(np.abs(y[k:end] - after) > band * abs(after - before))
            if outside.size and outside[-1] == end - k - 1:
                ticks = np.inf
            else:
                ticks = float(outside[-1] + 1) if outside.size else 0.0
            worst = ticks if np.isnan(worst) else max(worst, ticks)
    return float(worst * dt)


def time_to_learn(y, r, *, threshold: float, window: int = 1, dt: float = 1.0) -> float:
    """Time (s) of the first tick after which the ``window``-tick mean absolute error stays
    under ``threshold`` to the end of the run (:func:`time_to_converge`); ``inf`` if never.

    Examples
    --------
    >>> e = np.array([1.0, 0.5, 0.01, 0.0, 0.0])
    >>> time_to_learn(e, np.zeros(5), threshold=0.1, dt=0.5)
    1.0
    """
    check_real("threshold", threshold, low=0.0)
    _check_dt(dt)
    tick = time_to_converge(y, r, tol=threshold, window=window)
    return np.inf if tick is None else float(tick * dt)


def recovery_time(y, r, *, at: int, threshold: float, dt: float = 1.0,
                  lookahead: int = 0) -> float:
    """Time (s) from a disturbance at tick ``at`` to the first tick after which
    ``|r - y|`` (the largest over the channels) stays under ``threshold`` until the reference
    (any channel of it) next changes (or the run ends); ``inf`` if it does not recover.

    A controller shown the reference ``lookahead`` ticks ahead (a preview) answers its next
    change that much early, and may answer one just beyond the run: the window then ends
    ``lookahead`` ticks before the change, or before the run's end.

    Examples
    --------
    >>> y = np.array([0.0, 0.0, 0.5, 0.2, 0.05, 0.0])
    >>> recovery_time(y, np.zeros(6), at=2, threshold=0.1, dt=0.1)
    0.2
    >>> y_ahead = np.array([0.0, 0.0, 0.5, 0.05, 0.0, 0.3])  # moves a tick before the end
    >>> recovery_time(y_ahead, np.zeros(6), at=2, threshold=0.1, dt=0.1, lookahead=1)
    0.1
    """
    e = _abs_err(y, r)
    if not 0 <= at < len(e):
        raise ValueError(f"at={at} is outside the run's {len(e)} ticks")
    lookahead = check_int("lookahead", lookahead, low=0)
    check_real("threshold", threshold, low=0.0)
    _check_dt(dt)
    R = _columns(r)
    changes = sorted(k for j in range(R.shape[1]) for k, *_ in set_point_steps(R[:, j]))
    end = next((k for k in changes if k > at), len(e)) - lookahead
    outside = np.flatnonzero(e[at:end] >= threshold)
    if not outside.size:
        return 0.0
    if outside[-1] == end - at - 1:
        return np.inf
    return round(float((outside[-1] + 1) * dt), 12)


def total_variation(u) -> float:
    """Total variation of the action, ``sum_k |u[k+1] - u[k]|`` (summed over channels).

    Examples
    --------
    >>> total_variation([0.0, 1.0, -1.0, -1.0])
    3.0
    """
    u = np.asarray(u, dtype=float)
    u = u.reshape(len(u), -1)
    return float(np.abs(np.diff(u, axis=0)).sum()) if len(u) > 1 else 0.0


def limit_share(u, u_min: float, u_max: float, *, rtol: float = 1e-6) -> float:
    """Share of ticks at which the action is at a limit (within ``rtol`` of the range); with
    several actions (columns, the same limits), the share of their values at a limit.

    Examples
    --------
    >>> limit_share([-1.0, 0.0, 1.0, 1.0], -1.0, 1.0)
    0.75
    >>> limit_share([[-1.0, 0.0], [0.0, 0.0]], -1.0, 1.0)
    0.25
    """
    check_real("u_min", u_min)
    check_real("u_max", u_max)
    check_real("rtol", rtol, low=0.0)
    if not u_min < u_max:
        raise ValueError(f"u_min={u_min} and u_max={u_max}: need u_min < u_max")
    u = _columns(u)
    tol = rtol * (u_max - u_min)
    return float(np.mean((u <= u_min + tol) | (u >= u_max - tol)))


def band_share(y, low: float, high: float, *, start: int = 0) -> float:
    """Share of the ticks from ``start`` on at which ``y`` (first channel) is inside the band
    ``[low, high]``.

    Examples
    --------
    >>> band_share([0.0, 1.0, 1.5, 3.0], 1.0, 2.0), band_share([0.0, 1.0, 1.5, 3.0], 1.0, 2.0,
    ...                                                           start=2)
    (0.5, 0.5)
    """
    _check_band(low, high)
    check_int("start", start, low=0)
    y = _channel(y)[start:]
    if y.size == 0:
        raise ValueError(f"start={start} is past the run's ticks")
    return float(np.mean((y >= low) & (y <= high)))


def band_distance(y, low: float, high: float, *, start: int = 0) -> float:
    """Mean distance of ``y`` (first channel) to the band ``[low, high]`` from tick ``start``
    on: ``mean max(low - y, 0, y - high)``.

    Examples
    --------
    >>> band_distance([0.0, 1.0, 1.5, 3.0], 1.0, 2.0)
    0.5
    """
    _check_band(low, high)
    check_int("start", start, low=0)
    y = _channel(y)[start:]
    if y.size == 0:
        raise ValueError(f"start={start} is past the run's ticks")
    return float(np.mean(np.maximum(np.maximum(low - y, 0.0), y - high)))


def time_to_band(y, low: float, high: float, *, dt: float = 1.0) -> float:
    """Time (s, ``dt`` a tick) of the first tick at which ``y`` (first channel) is inside the
    band ``[low, high]``; ``inf`` if it never is.

    Examples
    --------
    >>> time_to_band([0.0, 0.5, 1.2, 3.0], 1.0, 2.0, dt=0.5), time_to_band([0.0], 1.0, 2.0)
    (1.0, inf)
    """
    _check_band(low, high)
    _check_dt(dt)
    inside = np.flatnonzero((_channel(y) >= low) & (_channel(y) <= high))
    return float(inside[0] * dt) if inside.size else np.inf


def reference_amplitude(r) -> float:
    """Half the range of the reference (first channel), or ``|r|`` for a constant one.

    Examples
    --------
    >>> reference_amplitude([-1.0, 3.0]), reference_amplitude([2.0, 2.0])
    (2.0, 2.0)
    """
    r = _channel(_rows("r", r))
    half = float(np.ptp(r)) / 2.0
    return half if half > 0 else float(np.abs(r).max())


def failed(y, r, *, status: str = "finished", last: int = 100) -> bool:
    """A failed run: it did not finish (diverged, faulted), or its mean absolute error over the
    ``last`` ticks is above the reference's amplitude (:func:`reference_amplitude`); with
    several channels (columns), that of any channel above its own reference's amplitude.

    Examples
    --------
    >>> failed(np.zeros(4), np.array([1.0, -1.0, 1.0, -1.0]), last=4)
    False
    >>> failed(np.zeros(4), np.ones(4), status="diverged")
    True
    """
    if not isinstance(status, str):
        raise TypeError(f"status={status!r} must be a run's status (a string such as "
                        "'finished' or 'diverged')")
    if status != "finished":
        return True
    Y, R = _columns(y), _columns(r)
    if R.shape[1] == 1:
        return bool(mae(y, r, last=last) > reference_amplitude(r))
    return any(mae(Y[:, j], R[:, j], last=last) > reference_amplitude(R[:, j])
               for j in range(R.shape[1]))
