"""References (the paper's targets): named profiles, arrays and callables of the tick.

A :class:`Target` maps ticks to reference values, vectorised: ``target(np.arange(n))`` has shape
``(n, n_r)``.  :func:`as_array` turns any accepted reference (a Target, a callable of the tick, a
scalar or an array) into the ``(steps, n_r)`` array ``simulate`` runs on.

Examples
--------
>>> import numpy as np
>>> s = sine(period=100)
>>> np.round(s(np.array([0, 25])), 6)[:, 0]
array([0., 1.])
>>> heating_tank_profile()(np.array([0, 300, 500, 899]))[:, 0].round(2)
array([35.  , 37.67, 32.  , 26.03])
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .validation import check_array, check_int, check_real


class Target:
    """A reference as a vectorised function of the tick.

    Parameters
    ----------
    fn : callable
        ``fn(ticks) -> array`` of shape ``(len(ticks),)`` or ``(len(ticks), n_r)``.
    name : str
        Description used in reports.
    """

    def __init__(self, fn: Callable[[np.ndarray], np.ndarray], name: str = "target"):
        if not callable(fn):
            raise TypeError(f"fn={fn!r:.80} is not callable: give a function of the ticks "
                            "fn(ticks) -> values (an array of values is a reference as it is, "
                            "without a Target)")
        if not isinstance(name, str):
            raise TypeError(f"name={name!r} must be a string (the reference's description)")
        self.fn = fn
        self.name = name

    def __call__(self, ticks) -> np.ndarray:
        k = np.atleast_1d(np.asarray(ticks))
        if k.size == 0:  # no tick: the channels of tick 0
            return self(np.zeros(1, dtype=int))[:0]
        out = _numbers(self.fn(k), f"reference {self!r}")
        if out.ndim == 0 or len(out) != len(k) or out.ndim > 2:
            raise ValueError(f"reference {self!r} gave values of shape {out.shape} for "
                             f"{len(k)} ticks: one value, or one row of values, per tick")
        return out.reshape(len(k), -1)

    def __repr__(self) -> str:
        return f"Target({self.name})"


def sine(period: float = 100.0, amplitude: float = 1.0, offset: float = 0.0,
         phase: float = 0.0) -> Target:
    """``offset + amplitude sin(2 pi k / period + phase)``; the paper's target by default."""
    period = check_real("period", period, low=0.0, low_open=True)
    amplitude = check_real("amplitude", amplitude)
    offset = check_real("offset", offset)
    phase = check_real("phase", phase)
    return Target(lambda k: offset + amplitude * np.sin(2 * np.pi * k / period + phase),
                  f"sine(period={period:g}, amplitude={amplitude:g})")


def constant(value: float | Sequence[float]) -> Target:
    """A constant set point (one value per reference channel)."""
    v = check_array("value", np.atleast_1d(value))
    if v.size == 0:
        raise ValueError(f"value={value!r} is empty: give one value per reference channel")
    return Target(lambda k: np.broadcast_to(v, (len(k), v.size)), f"constant({v.tolist()})")


def piecewise_linear(times: Sequence[float], values: Sequence[float], *, period: int | None = None,
                     name: str = "piecewise") -> Target:
    """Linear interpolation through ``(times, values)``; held after the last point, or repeated
    every ``period`` ticks.  Equal consecutive times make a step."""
    t = check_array("times", times)
    v = check_array("values", values, t.shape)
    if t.ndim != 1 or t.size < 1 or np.any(np.diff(t) < 0):
        raise ValueError(f"times={t.tolist()} must be a non-empty non-decreasing sequence")
    if period is not None:
        period = check_int("period", period, low=1)

    def fn(k):
        kk = np.mod(k, period) if period else k
        return np.interp(kk, t, v)

    return Target(fn, name)


def steps(levels: Sequence[float], duration: int, *, repeat: bool = True) -> Target:
    """Set-point steps: each level held ``duration`` ticks, cycling when ``repeat``."""
    lv = check_array("levels", levels)
    duration = check_int("duration", duration, low=1)
    if lv.ndim != 1 or lv.size < 1:
        raise ValueError(f"levels={levels!r} must be a non-empty sequence")

    def fn(k):
        idx = k // duration
        idx = np.mod(idx, lv.size) if repeat else np.minimum(idx, lv.size - 1)
        return lv[idx]

    return Target(fn, f"steps({lv.tolist()}, duration={duration})")


def ramp(start: float, stop: float, duration: int) -> Target:
    """From ``start`` to ``stop`` over ``duration`` ticks, then held."""
    duration = check_int("duration", duration, low=1)
    return piecewise_linear([0, duration], [start, stop], name=f"ramp({start}->{stop})")


def heating_tank_profile() -> Target:
    """The heating-tank benchmark target (degC), period 900 ticks.

    Four segments of 225 ticks: hold 35 (entered by a step from the previous segment's end),
    ramp 35 to 43, step down to 32 and hold, ramp 32 to 26; repeated.  The period equals the
    900-tick window of the paper's index, so the index does not depend on where it is read.
    The paper's own target is "much faster" than Waegeman et al.'s and not given numerically;
    this one is fixed as part of the benchmark.
    """
    def fn(k):
        kk = np.mod(k, 900).astype(float)
        seg, t = np.divmod(kk, 225.0)
        return np.select(
            [seg == 0, seg == 1, seg == 2],
            [np.full_like(kk, 35.0), 35.0 + 8.0 * t / 225.0, np.full_like(kk, 32.0)],
            32.0 - 6.0 * t / 225.0,
        )

    return Target(fn, "heating-tank profile (900-tick period)")


def square_wave(period: int = 200, amplitude: float = 1.0, offset: float = 0.0) -> Target:
    """``offset + amplitude`` for the first half of each ``period`` ticks, ``offset -
    amplitude`` for the second (``period`` an even number of ticks ``>= 2``).

    Examples
    --------
    >>> square_wave(period=4)(np.arange(5))[:, 0].tolist()
    [1.0, 1.0, -1.0, -1.0, 1.0]
    """
    period = check_int("period", period, low=2)
    if period % 2:
        raise ValueError(f"period={period} must be even: two halves of whole ticks")
    amplitude = check_real("amplitude", amplitude)
    offset = check_real("offset", offset)
    half = period // 2
    return Target(lambda k: offset + amplitude * np.where(np.mod(k, period) < half, 1.0, -1.0),
                  f"square(period={period}, amplitude={amplitude:g})")


def triangle(period: int = 400, amplitude: float = 1.0, offset: float = 0.0) -> Target:
    """Ramps up and down: from ``offset - amplitude`` to ``offset + amplitude`` over the first
    half of each ``period`` ticks and back over the second (``period >= 2``).

    Examples
    --------
    >>> triangle(period=4)(np.arange(5))[:, 0].tolist()
    [-1.0, 0.0, 1.0, 0.0, -1.0]
    """
    period = check_int("period", period, low=2)
    amplitude = check_real("amplitude", amplitude)
    offset = check_real("offset", offset)
    return piecewise_linear([0, period / 2, period],
                            [offset - amplitude, offset + amplitude, offset - amplitude],
                            period=period, name=f"triangle(period={period}, "
                                                f"amplitude={amplitude:g})")


def random_steps(duration: int = 200, amplitude: float = 1.0, min_change: float = 0.25,
                 seed: int = 0, offset: float = 0.0) -> Target:
    """Set-point steps of both signs and several sizes: a new level every ``duration`` ticks,
    drawn uniformly in ``offset +- amplitude`` (seeded by ``seed``), each differing from the
    one before by at least ``min_change * amplitude`` (``0 <= min_change < 1``); the first
    level is drawn too.  Negative ticks hold the first level.

    Examples
    --------
    >>> t = random_steps(duration=2, seed=1)
    >>> v = t(np.arange(8))[:, 0]
    >>> bool(np.all(v[::2] == v[1::2])), bool(np.all(np.abs(np.diff(v[::2])) >= 0.25))
    (True, True)
    """
    duration = check_int("duration", duration, low=1)
    amplitude = check_real("amplitude", amplitude, low=0.0, low_open=True)
    min_change = check_real("min_change", min_change, low=0.0, high=1.0, high_open=True)
    seed = check_int("seed", seed, low=0)
    offset = check_real("offset", offset)

    def levels(n: int) -> np.ndarray:
        rng = np.random.default_rng(seed)
        out = np.empty(n)
        last = np.nan
        for i in range(n):
            while True:
                v = rng.uniform(-1.0, 1.0)
                if not abs(v - last) < min_change:  # the first (last = nan) is always taken
                    break
            out[i] = last = v
        return offset + amplitude * out

    def fn(k):
        idx = np.maximum(k, 0) // duration
        return levels(int(idx.max()) + 1 if idx.size else 1)[idx]

    return Target(fn, f"random_steps(duration={duration}, amplitude={amplitude:g}, "
                      f"seed={seed})")


def reference_model(period: int = 200, amplitude: float = 1.0, time_constant: float = 10.0,
                    gain: float = 1.0, offset: float = 0.0) -> Target:
    """The output ``y_m`` of the first-order reference model ``T dy_m/dt = -y_m + g u_c`` driven
    by the square wave ``u_c`` (:func:`square_wave` of ``period`` and ``amplitude``), sampled
    exactly per tick (``y_m[k+1] = a y_m[k] + (1 - a) g u_c[k]``, ``a = exp(-1 / T)``, ``T`` in
    ticks ``> 0``), from rest (``y_m[0] = 0``; negative ticks hold it), plus ``offset``.

    Examples
    --------
    >>> ym = reference_model(period=400, time_constant=10.0)(np.array([0, 1, 10, 199]))[:, 0]
    >>> ym.round(4).tolist()
    [0.0, 0.0952, 0.6321, 1.0]
    """
    command = square_wave(period, amplitude)
    time_constant = check_real("time_constant", time_constant, low=0.0, low_open=True)
    gain = check_real("gain", gain)
    offset = check_real("offset", offset)
    a = float(np.exp(-1.0 / time_constant))

    def fn(k):
        k = np.maximum(k, 0)
        n = int(k.max()) + 1 if k.size else 1
        uc = command(np.arange(n))[:, 0]
        ym = np.zeros(n)
        for i in range(1, n):
            ym[i] = a * ym[i - 1] + (1.0 - a) * gain * uc[i - 1]
        return offset + ym[k]

    return Target(fn, f"reference_model(period={period}, time_constant={time_constant:g})")


def set_points(times: Sequence[int], values: Sequence[Sequence[float]]) -> Target:
    """Piecewise-constant set points of one or several channels: from tick ``times[i]`` on the
    reference is ``values[i]`` (one value per channel), before ``times[0]`` it is
    ``values[0]``; ``times`` strictly increasing non-negative integers.  Each channel may step
    at its own ticks (repeat the other channels' values).

    Examples
    --------
    >>> t = set_points([0, 2, 3], [[0.0, 1.0], [0.5, 1.0], [0.5, -1.0]])
    >>> t(np.arange(4)).tolist()
    [[0.0, 1.0], [0.0, 1.0], [0.5, 1.0], [0.5, -1.0]]
    """
    t = [check_int(f"times[{i}]", v, low=0) for i, v in enumerate(times)]
    if not t or any(b <= a for a, b in zip(t, t[1:], strict=False)):
        raise ValueError(f"times={list(times)!r} must be a non-empty strictly increasing "
                         "sequence of ticks")
    v = check_array("values", values)
    if v.ndim == 0 or len(v) != len(t) or v.ndim > 2:
        raise ValueError(f"values has shape {v.shape}: give one value (or one row of values, "
                         f"one per channel) for each of the {len(t)} times")
    v = v.reshape(len(t), -1)
    starts = np.array(t)

    def fn(k):
        return v[np.maximum(np.searchsorted(starts, k, side="right") - 1, 0)]

    return Target(fn, f"set_points({len(t)} levels, {v.shape[1]} channels)")


#: The references of ordinary control tasks, by the name a scenario's ``kind`` gives.
TASK_REFERENCES = {
    "square-wave": square_wave,
    "triangle": triangle,
    "random-steps": random_steps,
    "reference-model": reference_model,
    "set-points": set_points,
}


def _numbers(value, what: str) -> np.ndarray:
    """``value`` as a float array, or a ``ValueError`` saying what a reference may be."""
    try:
        if isinstance(value, str | bytes) or np.asarray(value).dtype.kind in "USVO":
            raise TypeError
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} = {value!r:.80} is not numbers: give a number, an array of "
                         "shape (ticks,) or (ticks, channels), a Target of "
                         "ideomotor_ctrl.targets or a callable of the tick returning "
                         "numbers of one shape") from None


def as_array(reference, steps: int, n_r: int | None = None) -> np.ndarray:
    """The reference for ticks ``0`` to ``steps - 1`` as an array of shape ``(steps, n_r)``.

    Accepts a :class:`Target`, a callable of the (integer) tick, a scalar, or an array with at
    least ``steps`` rows.
    """
    steps = check_int("steps", steps, low=0)
    if isinstance(reference, Target):
        out = reference(np.arange(steps))
    elif callable(reference):
        ticks = range(steps) if steps else range(1)  # no tick: the channels of tick 0
        out = _numbers([np.atleast_1d(reference(k)) for k in ticks],
                       "reference (a callable of the tick)")
        out = out.reshape(len(ticks), -1)[:steps]
    else:
        arr = _numbers(reference, "reference")
        if arr.ndim == 0:
            arr = np.full((steps, 1), float(arr))
        if arr.ndim == 1:
            arr = arr[:, None]
        elif arr.ndim > 2:
            arr = arr.reshape(arr.shape[0], -1)
        if arr.shape[0] < steps:
            raise ValueError(f"reference has {arr.shape[0]} ticks: {steps} are needed "
                             "(the run's steps plus the controller's preview)")
        out = arr[:steps]
    if n_r is not None and out.shape[1] != n_r:
        raise ValueError(f"reference has {out.shape[1]} channels: the controller expects {n_r}")
    bad = np.flatnonzero(~np.isfinite(out).all(axis=1))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"reference is {out[k].tolist()} at tick {k} ({bad.size} ticks are "
                         "not finite): allowed finite numbers")
    return out
