"""Integral action around the IDRNN's tick (not in the paper): the tick runs on the reference
shifted by ``z``, the sum of the small tracking errors, so an offset the learned inverse leaves
(a drifting gain, an inexact inverse at the set point) is driven to zero.

The sum grows only on ticks whose error lies within a zone in every channel: conditional
integration, the anti-windup of Astrom and Hagglund (*Advanced PID Control*, 2006, sec. 3.5),
so the large errors of a set-point step or a load never wind it up and the learned inverse
handles those alone.  The error is the tracking error ``r[k] - y[k]``: a controller shown the
reference ``preview`` ticks ahead keeps the references on their way (:func:`due`), so it
compares ``y[k]`` with the reference it was shown ``preview`` ticks before, not with
``r[k + preview]``.

Examples
--------
>>> import numpy as np
>>> z = np.zeros(1)
>>> integrate(z, np.array([0.5]), np.array([0.25]), gain=0.5, zone=0.5).tolist()
[0.125]
>>> integrate(z, np.array([0.5]), np.array([-0.5]), gain=0.5, zone=0.5).tolist()  # outside
[0.125]
>>> shifted(np.array([0.5]), z).tolist()
[0.625]
"""

from __future__ import annotations

import numpy as np


def shifted(r: np.ndarray, z: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """The reference the tick runs on: ``r + z`` (into ``out`` where given).

    Examples
    --------
    >>> shifted(np.array([1.0, 2.0]), np.array([0.1, -0.1])).tolist()
    [1.1, 1.9]
    """
    return np.add(r, z, out=out)


def integrate(z: np.ndarray, r: np.ndarray, y: np.ndarray, *, gain: float, zone: float,
              work: np.ndarray | None = None) -> np.ndarray:
    """``z += gain (r - y)`` in place where ``|r - y| < zone`` in every channel, else ``z``
    unchanged; returns ``z`` (``work``: a buffer of ``z``'s shape for the error).

    Examples
    --------
    >>> z = np.zeros(2)
    >>> integrate(z, np.array([1.0, 1.0]), np.array([0.5, 1.0]), gain=0.5, zone=0.75).tolist()
    [0.25, 0.0]
    """
    error = np.subtract(r, y, out=work)
    # -zone < error < zone in every channel, in two C reductions and without a copy
    if np.maximum.reduce(error) < zone and np.minimum.reduce(error) > -zone:
        error *= gain
        z += error
    return z


def due(queue: np.ndarray, r: np.ndarray, tick: int, out: np.ndarray) -> np.ndarray:
    """The reference due at ``tick`` (``r[tick]``) from ``queue``, the last ``preview =
    len(queue)`` references shown, ``r`` (``r[tick + preview]``) put in its place; into
    ``out``.  Before ``preview`` ticks have passed, the slot holds what the queue started with.

    Examples
    --------
    >>> queue, out = np.zeros((2, 1)), np.empty(1)
    >>> [due(queue, np.array([float(k + 2)]), k, out).item() for k in range(5)]
    [0.0, 0.0, 2.0, 3.0, 4.0]
    """
    slot = queue[tick % queue.shape[0]]
    out[...] = slot
    slot[...] = r
    return out


__all__ = ["due", "integrate", "shifted"]
