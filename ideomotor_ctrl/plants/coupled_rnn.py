"""Two of the paper's random networks, cross-coupled through their inputs: a 2 x 2 plant.

Network ``i`` (a :class:`~ideomotor_ctrl.plants.RandomRNN` with two inputs, the paper's
equations) is driven by its own action and, scaled by ``coupling``, by the other's::

    x_i[k+1] = f_i(x_i[k], [u_i[k], coupling * u_j[k]])      (j = 1 - i)
    y_i[k]   = c_i' x_i[k]

so ``B_i = [b_i1, coupling b_i2]``: ``coupling = 0`` gives two independent single-loop
networks, ``coupling = 1`` two networks that each see both actions with the same weight.  Not
in the paper: a multivariable version of its first environments.  The two networks are drawn
from two independent children of ``seed`` (``numpy.random.Generator.spawn``).

Examples
--------
>>> p = CoupledRNN(seed=0)
>>> p.n_u, p.n_y, p.n_x
(2, 2, 10)
"""

from __future__ import annotations

import numpy as np

from ..seeding import generator
from ..validation import check_real
from .base import Plant
from .random_rnn import RandomRNN


class CoupledRNN(Plant):
    """Two random recurrent networks (:class:`~ideomotor_ctrl.plants.RandomRNN`), each
    driven by its own action and ``coupling`` times the other's.

    Parameters
    ----------
    coupling : float
        Weight of the other network's action, ``>= 0``; default 0.5.
    seed : int, SeedSequence or Generator, optional
        Fixes both draws.
    name : str
        Name of the plant.
    **params
        Of each :class:`~ideomotor_ctrl.plants.RandomRNN` (``n``, ``leak``, ``tau``,
        ``sigma``, ``kappa``, ``gamma``, ``x0_std``); default the paper's converging regime
        (``leak = 1``, ``tau = 0.1``).

    Examples
    --------
    >>> p = CoupledRNN(coupling=0.0, seed=1)
    >>> x = p.update(p.x0, np.array([1.0, 0.0]))
    >>> bool(np.array_equal(x[5:], p.networks[1].update(p.x0[5:], np.zeros(2))))
    True
    """

    def __init__(self, coupling: float = 0.5, *, seed=None, name: str = "rnn-coupled",
                 **params):
        self.coupling = check_real("coupling", coupling, low=0.0)
        if "n_u" in params:
            raise ValueError(f"n_u={params['n_u']!r}: CoupledRNN's networks have two inputs "
                             "each (their own action and the other's)")
        params.setdefault("leak", 1.0)
        params.setdefault("tau", 0.1)
        streams = generator(seed).spawn(2)
        self.networks = tuple(RandomRNN(seed=s, n_u=2, name=f"{name}[{i}]", **params)
                              for i, s in enumerate(streams))
        self._n = self.networks[0].n_x
        self._setup(name=name, x0=np.concatenate([net.x0 for net in self.networks]), n_u=2,
                    n_y=2,
                    state_names=[f"x{i}[{j}]" for i in (1, 2) for j in range(self._n)],
                    input_labels=[f"stimulus u[{i}] (dimensionless)" for i in range(2)],
                    output_labels=[f"read-out y[{i}] (dimensionless)" for i in range(2)])

    def _dynamics(self, x, u, ops):
        n, c = self._n, self.coupling
        first = self.networks[0].update(x[0:n], ops.concat([u[0], c * u[1]]), ops)
        second = self.networks[1].update(x[n : 2 * n], ops.concat([u[1], c * u[0]]), ops)
        return ops.concat([first, second])

    def _measure(self, x, ops):
        n = self._n
        return ops.concat([self.networks[0].output(x[0:n], ops),
                           self.networks[1].output(x[n : 2 * n], ops)])


__all__ = ["CoupledRNN"]
