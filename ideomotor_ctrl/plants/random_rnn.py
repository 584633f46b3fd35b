"""Random recurrent networks, the paper's first environments.

Paper, section "Learning to control random neural networks"::

    x[k+1] = (1 - lbar * taubar) x[k] + taubar * Wbar tanh(x[k]) + b u[k]
    y[k]   = c' x[k]

with the entries of ``Wbar``, ``b``, ``c`` i.i.d. ``N(0, sigmabar^2)``, ``N(0, kappabar^2)``,
``N(0, gammabar^2)``.  The paper prints ``tau`` (the network's) before ``Wbar``; read as
``taubar``, the plant's own time constant.  The initial state is not given by the paper; ours is
drawn ``N(0, x0_std^2)`` from the same seed.

The regime names (converging, oscillatory, diverging) describe the paper's hand-picked draws, not
a guarantee: with the "converging" parameters some draws oscillate.  :func:`regime` tells what a
given draw does when run freely.
"""

from __future__ import annotations

import numpy as np

from ..seeding import generator
from ..validation import check_int, check_plant, check_real
from .base import InputDelay, Plant


class RandomRNN(Plant):
    """A driven random recurrent network with a linear read-out.

    Parameters
    ----------
    n : int
        Number of neurons (paper: 5).
    leak : float
        ``lbar`` (paper: 1, or 0 for the diverging case).
    tau : float
        ``taubar`` (paper: 0.1, or 0.15 for the oscillatory case).
    sigma, kappa, gamma : float
        Standard deviations of ``Wbar``, ``b`` and ``c`` (paper: 1 each).
    n_u : int
        Number of actions (paper: 1); ``b`` becomes ``n x n_u``.
    x0_std : float
        Standard deviation of the drawn initial state (0 starts at rest).
    seed : int, SeedSequence or Generator, optional
        Fixes the draw.
    name : str, optional
        Name of the plant.

    Examples
    --------
    >>> p = RandomRNN(seed=3)
    >>> p.W.shape, p.B.shape, p.C.shape
    ((5, 5), (5, 1), (1, 5))
    """

    def __init__(
        self,
        n: int = 5,
        leak: float = 1.0,
        tau: float = 0.1,
        sigma: float = 1.0,
        kappa: float = 1.0,
        gamma: float = 1.0,
        *,
        n_u: int = 1,
        x0_std: float = 1.0,
        seed=None,
        name: str = "rnn",
    ):
        self.n = check_int("n", n, low=1)
        self.leak = check_real("leak", leak, low=0.0)
        self.tau = check_real("tau", tau, low=0.0, low_open=True)
        self.sigma = check_real("sigma", sigma, low=0.0)
        self.kappa = check_real("kappa", kappa, low=0.0)
        self.gamma = check_real("gamma", gamma, low=0.0)
        n_u = check_int("n_u", n_u, low=1)
        x0_std = check_real("x0_std", x0_std, low=0.0)
        rng = generator(seed)
        self.W = rng.normal(0.0, self.sigma, (self.n, self.n))
        self.B = rng.normal(0.0, self.kappa, (self.n, n_u))
        self.C = rng.normal(0.0, self.gamma, (1, self.n))
        self.decay = 1.0 - self.leak * self.tau
        self._setup(name=name, x0=rng.normal(0.0, x0_std, self.n), n_u=n_u, n_y=1,
                    input_labels=[f"stimulus u[{i}] (dimensionless)" for i in range(n_u)],
                    output_labels=["read-out y (dimensionless)"])

    def _dynamics(self, x, u, ops):
        return self.decay * x + self.tau * ops.matmul(self.W, ops.tanh(x)) + ops.matmul(self.B, u)

    def _measure(self, x, ops):
        return ops.matmul(self.C, x)


def regime(plant: Plant, steps: int = 3000, tail: int = 500, big: float = 1e6) -> str:
    """Classify a draw's free run (zero input): ``"converging"``, ``"oscillatory"`` or
    ``"diverging"``.

    Diverging: the state norm exceeds ``big``, or its maximum over the last ``tail`` ticks is
    10 % above that over the ``tail`` ticks before (with ``lbar = 0`` the growth is linear, as
    ``tanh`` is bounded); converging: the output's range over the last ``tail`` ticks is below
    1e-6 of its scale; else oscillatory.

    Examples
    --------
    >>> regime(RandomRNN(leak=0.0, seed=1)) in ("converging", "oscillatory", "diverging")
    True
    """
    check_plant("plant", plant)
    steps = check_int("steps", steps, low=2)
    tail = check_int("tail", tail, low=1, high=steps // 2)
    big = check_real("big", big, low=0.0, low_open=True)
    xs, ys = plant.free_response(steps)
    norms = np.linalg.norm(xs, axis=1)
    growing = norms[-tail:].max() > 1.1 * norms[-2 * tail : -tail].max()
    if not np.all(np.isfinite(norms)) or norms[-1] > big or growing:
        return "diverging"
    y_tail = ys[-tail:, 0]
    if np.ptp(y_tail) <= 1e-6 * max(1.0, float(np.abs(y_tail).max())):
        return "converging"
    return "oscillatory"


def delayed_rnn(delay: int = 50, *, seed=None, **params) -> Plant:
    """The paper's delayed random network: ``b u[k - delay]``, ``lbar = 1``, ``taubar = 0.1``.

    Examples
    --------
    >>> from ideomotor_ctrl.plants import delayed_rnn
    >>> plant = delayed_rnn(seed=3)
    >>> plant.name, plant.delay
    ('rnn-delayed', 50)
    """
    params.setdefault("leak", 1.0)
    params.setdefault("tau", 0.1)
    return InputDelay(RandomRNN(seed=seed, **params), delay, name="rnn-delayed")
