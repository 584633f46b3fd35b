"""The paper's linear oscillator with one positive control direction (delayed section)::

    [y; x][k+1] = [y; x][k] + 0.1 [[-0.05, -1], [1, -0.05]] [y; x][k] + 0.1 u[k] [1; 0.5]

The output is the first component.  Both state components are pushed the same way by ``u``,
but one excites and the other inhibits, so the effect of an action shows only a few ticks later:
the instantaneous IDRNN fails here and the delayed one (``delay=20``) succeeds (paper, Fig. 5).
"""

from __future__ import annotations

import numpy as np

from ..validation import check_array
from .base import Plant


class LinearOscillator(Plant):
    """Linear oscillator ``x[k+1] = A x[k] + B u[k]``, ``y = x[0]`` (paper's values by default).

    Parameters
    ----------
    x0 : array_like of shape (2,), optional
        Initial state; the paper gives none, ours is ``[0, 0]``.
    name : str
        Name of the plant.

    Examples
    --------
    >>> p = LinearOscillator()
    >>> p.A
    array([[ 0.995, -0.1  ],
           [ 0.1  ,  0.995]])
    """

    def __init__(self, x0=(0.0, 0.0), *, name: str = "linear-oscillator"):
        self.A = np.eye(2) + 0.1 * np.array([[-0.05, -1.0], [1.0, -0.05]])
        self.B = 0.1 * np.array([[1.0], [0.5]])
        self.C = np.array([[1.0, 0.0]])
        self._setup(name=name, x0=check_array("x0", x0, (2,)), n_u=1, n_y=1,
                    state_names=["y", "x"], input_labels=["u (dimensionless)"],
                    output_labels=["y (dimensionless)"])

    def _dynamics(self, x, u, ops):
        return ops.matmul(self.A, x) + ops.matmul(self.B, u)

    def _measure(self, x, ops):
        return ops.matmul(self.C, x)
