"""A user's python-control system as a plant, and a discretising wrapper for continuous ones.

:func:`from_iosystem` makes any discrete-time python-control system without direct feedthrough a
:class:`~ideomotor_ctrl.plants.base.Plant` (limits, initial state, optional scaling), usable by
``simulate``, ``closed_loop`` and every controller.  A continuous-time system is refused with
what to do: ``control.sample_system(sys, Ts)`` for a linear one, :func:`discretize` for a
nonlinear one.  A system with feedthrough is refused too: at each tick the plant
shows ``y[k]`` before the controller chooses ``u[k]``.

What a user's system must be, and how feedthrough is probed, is said in
:mod:`ideomotor_ctrl.iosys.systems` (:func:`~ideomotor_ctrl.iosys.plant_system`), the module that
imports python-control; this one only wraps the checked system.

Which IDRNN.  A sampled continuous-time system of relative degree two or more moves its output
mostly a tick or more after the action: its one-step gain (the first Markov parameter ``C B``)
is small, and Algorithm 2's one-step inverse asks for large corrections of it.
``IDRNN.for_plant`` measures this (:func:`~ideomotor_ctrl.protocols.onset_ratio`) and runs the
delayed form, Algorithm 3, there: the README's sampled second-order lag is tracked on the
paper's sine by ``IDRNN.for_plant(plant)`` (``delay`` 5) within ``|u| <= 1`` and ``|u| <= 3``.
Since the default bounds ``P_a`` (``mu_a = 1e-4``) Algorithm 2 (``delay=0``) tracks it too,
more closely, on every one of 6 controller seeds in both ranges; with ``mu_a = 1e-10`` it
missed it (``tests/test_docs.py`` counts these over 6 seeds; one seed's outcome can turn on
round-off).  Where the action shows only ``d`` ticks on (a dead time), the delayed form is the
one meant for it.

Time.  A nonlinear system's functions are called with ``t = k dt`` at tick ``k``, as
``control.input_output_response`` calls them (``dt = True`` counts ticks): the plant is
``time_varying``, and ``simulate`` gives it the time.  Linear systems keep their matrices,
so their CasADi form (:mod:`~ideomotor_ctrl.plants.casadi_form`) exists; a nonlinear system's
functions are numpy code of the user's and have none (the NMPC cannot use it).

Examples
--------
>>> import numpy as np, control
>>> import ideomotor_ctrl as ic
>>> sys = control.ss([[0.9, 0.1], [0.0, 0.8]], [[0.0], [1.0]], [[1.0, 0.0]], 0, dt=True)
>>> plant = ic.plants.from_iosystem(sys, u_min=-1, u_max=1, name="lag")
>>> plant.n_x, plant.n_u, plant.n_y, plant.update(plant.x0, [5.0])
(2, 1, 1, array([0., 1.]))
"""

from __future__ import annotations

import numpy as np

from ..iosys.systems import discretize, plant_system
from ..ops import NUMPY
from .base import Plant, Scaling


class IOSystemPlant(Plant):
    """A plant whose equations are a python-control system's (see :func:`from_iosystem`).

    Examples
    --------
    >>> import control
    >>> sys = control.ss([[0.5]], [[1.0]], [[1.0]], 0, dt=True, name="lag")
    >>> IOSystemPlant(sys, x0=None).update([1.0], [1.0])
    array([1.5])
    """

    def __init__(self, sys, *, x0, u_min=None, u_max=None, scaling: Scaling | None = None,
                 name: str | None = None):
        checked = plant_system(sys, x0)
        sys = self.sys = checked.sys
        self._linear = checked.matrices is not None
        if self._linear:
            self.A, self.B, self.C = checked.matrices
        self.time_varying = not self._linear
        x0 = np.zeros(sys.nstates) if x0 is None else np.atleast_1d(np.asarray(x0, float))
        if scaling is not None and not isinstance(scaling, Scaling):
            raise ValueError(f"scaling={scaling!r} must be a plants.Scaling")
        self._setup(name=name or sys.name, x0=x0, n_u=sys.ninputs, n_y=sys.noutputs,
                    dt=checked.dt, u_min=u_min, u_max=u_max, scaling=scaling,
                    state_names=list(sys.state_labels), input_names=list(sys.input_labels),
                    output_names=list(sys.output_labels))

    def _dynamics(self, x, u, ops, t: float = 0.0):
        if self._linear:
            return ops.matmul(self.A, x) + ops.matmul(self.B, u)
        self._numpy_only(ops)
        return np.asarray(self.sys.dynamics(t, x, u), dtype=float).reshape(-1)

    def _measure(self, x, ops, t: float = 0.0):
        if self._linear:
            return ops.matmul(self.C, x)
        self._numpy_only(ops)
        return np.asarray(self.sys.output(t, x, np.zeros(self.n_u)), dtype=float).reshape(-1)

    def _numpy_only(self, ops):
        if ops is not NUMPY:
            raise TypeError(f"plant {self.name!r} wraps a nonlinear python-control system: its "
                            f"equations are numpy code and have no {ops.name} form")


def from_iosystem(sys, *, u_min=None, u_max=None, x0=None, scaling: Scaling | None = None,
                  name: str | None = None) -> Plant:
    """Any discrete-time python-control system without feedthrough as a plant.

    Parameters
    ----------
    sys : control.NonlinearIOSystem, StateSpace or TransferFunction
        Discrete-time (``dt=True`` or a sampling time), no direct feedthrough.
    u_min, u_max : float or array_like, optional
        Input limits (physical units); none by default.
    x0 : array_like, optional
        Default initial state (default zeros, or the system's ``x0`` attribute if it has one).
    scaling : Scaling, optional
        Normalisation of the signals the controller sees (default identity).
    name : str, optional
        Plant name (default the system's).

    Returns
    -------
    Plant

    Raises
    ------
    ValueError
        For a continuous-time system (use ``control.sample_system`` or :func:`discretize`), a
        system with feedthrough, or mismatched ``x0``; the message names the system.

    Examples
    --------
    >>> import control
    >>> import ideomotor_ctrl as ic
    >>> ct = control.ss([[-1.0]], [[1.0]], [[1.0]], 0, name="lag")
    >>> ic.plants.from_iosystem(ct)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: system 'lag' is continuous-time (dt=0): ... control.sample_system(sys, Ts) ...
    >>> ic.plants.from_iosystem(control.sample_system(ct, 0.1)).dt
    0.1
    """
    if x0 is None and hasattr(sys, "x0"):
        x0 = sys.x0
    return IOSystemPlant(sys, x0=x0, u_min=u_min, u_max=u_max, scaling=scaling, name=name)


__all__ = ["IOSystemPlant", "discretize", "from_iosystem"]
