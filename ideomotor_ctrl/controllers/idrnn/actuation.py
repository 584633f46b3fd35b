"""The IDRNN's actuation, apart from learning: the action range and its widening, the rate
limit, and the babbling of the warm-up.

Examples
--------
>>> import numpy as np
>>> act = Actuation(n_u=1, u_min=-100.0, u_max=100.0, u_start=10.0, widen_after=2,
...                 du_max=np.inf, learn=True)
>>> act.limit(np.array([50.0]), act.start_range()).tolist()
[10.0]
"""

from __future__ import annotations

import math

import numpy as np

#: A widened limit doubles its distance from the range's centre (``widen_after``).
WIDEN_FACTOR = 2.0


class Actuation:
    """Action range ``[u_min, u_max]`` starting at ``c +- u_start`` and widening where the
    action holds a limit ``widen_after`` ticks, and the rate limit ``du_max``.

    Parameters
    ----------
    n_u : int
        Number of actions.
    u_min, u_max, u_start, du_max : float or array_like
        As :class:`~ideomotor_ctrl.controllers.idrnn.IDRNNConfig` (broadcast to ``n_u``).
    widen_after : int
        Ticks a limit is held before it widens (0: never).
    learn : bool
        The frozen form never widens.
    """

    def __init__(self, *, n_u: int, u_min, u_max, u_start, widen_after: int, du_max,
                 learn: bool):
        self.n_u = n_u
        self.u_min = np.array(np.broadcast_to(u_min, (n_u,)), dtype=float)
        self.u_max = np.array(np.broadcast_to(u_max, (n_u,)), dtype=float)
        self.u_start = np.array(np.broadcast_to(u_start, (n_u,)), dtype=float)
        self.du_max = np.array(np.broadcast_to(du_max, (n_u,)), dtype=float)
        self.widen_after = widen_after
        finite = np.isfinite(self.u_min) & np.isfinite(self.u_max)
        self.centre = 0.5 * (np.where(finite, self.u_min, 0.0)
                             + np.where(finite, self.u_max, 0.0))
        self.start = (np.maximum(self.centre - self.u_start, self.u_min),
                      np.minimum(self.centre + self.u_start, self.u_max))
        narrower = bool(np.any((self.start[0] > self.u_min) | (self.start[1] < self.u_max)))
        #: Whether the range in use widens (then it lives in the controller's state).
        self.widening = learn and widen_after > 0 and narrower
        self.rate_limited = bool(np.isfinite(self.du_max).any())

    def start_range(self) -> tuple[np.ndarray, np.ndarray]:
        """The range at the start, ``(low, high)`` (views)."""
        return self.start

    def limit(self, u: np.ndarray, bounds: tuple[np.ndarray, np.ndarray],
              previous: np.ndarray | None = None) -> np.ndarray:
        """``u`` clipped in place to ``previous +- du_max`` (an action: the previous tick's;
        skipped without a rate limit or ``previous``), then to ``bounds`` (the range in use).

        Examples
        --------
        >>> import numpy as np
        >>> act = Actuation(n_u=1, u_min=-1.0, u_max=1.0, u_start=np.inf, widen_after=0,
        ...                 du_max=0.5, learn=True)
        >>> act.limit(np.array([0.9]), act.start_range(), previous=np.array([0.0])).tolist()
        [0.5]
        """
        if previous is not None and self.rate_limited:
            np.maximum(u, previous - self.du_max, out=u)
            np.minimum(u, previous + self.du_max, out=u)
        lo, hi = bounds
        np.maximum(u, lo, out=u)
        return np.minimum(u, hi, out=u)

    def widen(self, u: np.ndarray, u_low: np.ndarray, u_high: np.ndarray,
              u_held: np.ndarray) -> None:
        """Count the ticks the action ``u`` holds each limit of the range in use
        (``u_low``, ``u_high``; counts ``u_held``, shape ``(2, n_u)``, all in place), and
        widen a limit held ``widen_after`` ticks since the other was last held.

        Examples
        --------
        >>> import numpy as np
        >>> act = Actuation(n_u=1, u_min=-100.0, u_max=100.0, u_start=10.0, widen_after=1,
        ...                 du_max=np.inf, learn=True)
        >>> lo, hi, held = np.array([-10.0]), np.array([10.0]), np.zeros((2, 1))
        >>> act.widen(np.array([10.0]), lo, hi, held)
        >>> hi.tolist()
        [20.0]
        """
        for i in range(self.n_u):
            if u[i] >= u_high[i]:
                side, limit, bound = 1, u_high, self.u_max[i]
            elif u[i] <= u_low[i]:
                side, limit, bound = 0, u_low, self.u_min[i]
            else:
                continue
            held = u_held[:, i]
            held[1 - side] = 0.0
            held[side] += 1.0
            if held[side] >= self.widen_after:
                c = self.centre[i]
                wider = c + WIDEN_FACTOR * (limit[i] - c)
                limit[i] = min(wider, bound) if side else max(wider, bound)
                held[side] = 0.0


def babble_sequence(rng: np.random.Generator, *, ticks: int, n_u: int, amplitude: float,
                    coefficient: float, bounds: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """The warm-up's AR(1) babbling actions ``(ticks, n_u)``, stationary std ``amplitude``,
    clipped to ``bounds``: drawn once, a pure function of the generator's state.

    Examples
    --------
    >>> import numpy as np
    >>> seq = babble_sequence(np.random.default_rng(0), ticks=5, n_u=1, amplitude=1.0,
    ...                       coefficient=0.9, bounds=(np.array([-1.0]), np.array([1.0])))
    >>> seq.shape, bool(np.abs(seq).max() <= 1.0)
    ((5, 1), True)
    """
    c = coefficient
    w = rng.normal(0.0, amplitude * math.sqrt(1.0 - c * c), (ticks, n_u))
    seq = np.empty_like(w)
    prev = rng.normal(0.0, amplitude, n_u) if ticks else None
    for k in range(ticks):
        prev = c * prev + w[k]
        seq[k] = prev
    return np.clip(seq, bounds[0], bounds[1])
