"""Integral action around the IDRNN's tick (not in the paper): the tick runs on the reference
shifted by ``z``, the sum of the small tracking errors, so an offset the learned inverse leaves
(a drifting gain, an inexact inverse at the set point) is driven to zero.

The sum grows only on ticks whose error lies within a zone in every channel: conditional
integration, the anti-windup of Astrom and Hagglund (*Advanced PID Control*, 2006, sec. 3.5),
so the large errors of a set-point step or a load never wind it up and the learned inverse
handles those alone.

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


def shifted(r: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The reference the tick runs on: ``r + z``.

    Examples
    --------
    >>> shifted(np.array([1.0, 2.0]), np.array([0.1, -0.1])).tolist()
    [1.1, 1.9]
    """
    return r + z


def integrate(z: np.ndarray, r: np.ndarray, y: np.ndarray, *, gain: float,
              zone: float) -> np.ndarray:
    """``z += gain (r - y)`` in place where ``|r - y| < zone`` in every channel, else ``z``
    unchanged; returns ``z``.

    Examples
    --------
    >>> z = np.zeros(2)
    >>> integrate(z, np.array([1.0, 1.0]), np.array([0.5, 1.0]), gain=0.5, zone=0.75).tolist()
    [0.25, 0.0]
    """
    error = r - y
    if np.maximum.reduce(np.abs(error)) < zone:  # every channel (one C call, not np.all's)
        z += gain * error
    return z


__all__ = ["integrate", "shifted"]
