"""A user's python-control system as a plant, and a discretising wrapper for continuous ones.

:func:`from_iosystem` makes any discrete-time python-control system without direct feedthrough a
:class:`~ideomotor_ctrl.plants.base.Plant` (limits, initial state, optional scaling), usable by
``simulate``, ``closed_loop`` and every controller.  A continuous-time system is refused with
what to do: ``control.sample_system(sys, Ts)`` for a linear one, :func:`discretize` for a
nonlinear one.  A system with feedthrough is refused too: in the tick of DESIGN.md the plant
shows ``y[k]`` before the controller chooses ``u[k]``.

Feedthrough is read from ``D`` for a linear system and probed for a nonlinear one: the output
function is evaluated at the initial state with ``u = 0`` and with ``n_u + 2`` random inputs of
scale 1 (fixed seed); any change of the output beyond ``1e-12`` relative means it depends on
``u``.  The probe can miss a dependence that vanishes near ``x0`` and ``|u| <= 3``; an output
function that does not read ``u`` is never refused.

Which IDRNN.  A sampled continuous-time system of relative degree two or more moves its output
mostly a tick or more after the action: its one-step gain (the first Markov parameter ``C B``)
is small, and Algorithm 2's one-step inverse asks for large corrections of it.  Give it the
delayed form, ``IDRNN(delay=d)``: the README's sampled second-order lag is tracked on the
paper's sine by ``IDRNN(delay=2)`` and missed by the default Algorithm 2.  Algorithm 2 with the
paper's slower reservoir (``tau=0.1``) tracks that lag within ``|u| <= 1`` on most controller
seeds but within ``|u| <= 3`` on few: do not rely on it (``tests/test_docs.py`` counts each of
these over 10 seeds; one seed's outcome can turn on round-off).  Where the action
shows only ``d`` ticks on (a dead time), the delayed form is the one meant for it too.

Time.  A :class:`~ideomotor_ctrl.plants.base.Plant` has no clock, so the system's functions are
called with ``t = 0``: the system must be time invariant.  Linear systems keep their matrices,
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

from ..ops import NUMPY
from ..validation import check_choice, check_int, check_real
from .base import Plant, Scaling

METHODS = ("rk4", "euler")


def _discrete_dt(sys, label: str):
    dt = sys.dt
    if dt is None:
        raise ValueError(f"system {label} has an unspecified timebase (dt=None): give it dt=True "
                         "(discrete, unspecified sampling time) or its sampling time")
    if dt is not True and dt == 0:
        raise ValueError(
            f"system {label} is continuous-time (dt=0): a plant is discrete-time. Sample it "
            "first: control.sample_system(sys, Ts) for a linear system, or "
            "ideomotor_ctrl.plants.discretize(sys, Ts) (Runge-Kutta 4) for a nonlinear one")
    return dt


def _feedthrough(sys, x0: np.ndarray) -> bool:
    import control

    if isinstance(sys, control.StateSpace):
        return bool(np.any(np.asarray(sys.D) != 0))
    if getattr(sys, "outfcn", "absent") is None:
        return False
    rng = np.random.default_rng(0)
    y0 = np.asarray(sys.output(0, x0, np.zeros(sys.ninputs)), dtype=float)
    for _ in range(sys.ninputs + 2):
        y = np.asarray(sys.output(0, x0, rng.normal(size=sys.ninputs)), dtype=float)
        if np.any(np.abs(y - y0) > 1e-12 * (1.0 + np.abs(y0))):
            return True
    return False


class IOSystemPlant(Plant):
    """A plant whose equations are a python-control system's (see :func:`from_iosystem`)."""

    def __init__(self, sys, *, x0, u_min=None, u_max=None, scaling: Scaling | None = None,
                 name: str | None = None):
        import control

        if isinstance(sys, control.TransferFunction):
            sys = control.ss(sys)
        label = repr(sys.name)
        dt = _discrete_dt(sys, label)
        self.sys = sys
        self._linear = isinstance(sys, control.StateSpace)
        if self._linear:
            self.A, self.B = np.asarray(sys.A, float), np.asarray(sys.B, float)
            self.C = np.asarray(sys.C, float)
        x0 = np.zeros(sys.nstates) if x0 is None else np.atleast_1d(np.asarray(x0, float))
        if x0.shape != (sys.nstates,):
            raise ValueError(f"x0 has shape {x0.shape}: system {label} has {sys.nstates} states")
        if sys.ninputs < 1 or sys.noutputs < 1:
            raise ValueError(f"system {label} has {sys.ninputs} inputs and {sys.noutputs} "
                             "outputs: a plant needs at least one of each")
        if _feedthrough(sys, x0):
            raise ValueError(
                f"system {label} has direct feedthrough (its output {sys.output_labels} depends "
                f"on its input {sys.input_labels} at the same tick): a plant shows y[k] before "
                "u[k] is chosen. Move the feedthrough into the state (delay the output one "
                "tick, e.g. with a state holding the last output) or into the controller")
        if scaling is not None and not isinstance(scaling, Scaling):
            raise ValueError(f"scaling={scaling!r} must be a plants.Scaling")
        self._setup(name=name or sys.name, x0=x0, n_u=sys.ninputs, n_y=sys.noutputs, dt=dt,
                    u_min=u_min, u_max=u_max, scaling=scaling,
                    state_names=list(sys.state_labels), input_names=list(sys.input_labels),
                    output_names=list(sys.output_labels))

    def _dynamics(self, x, u, ops):
        if self._linear:
            return ops.matmul(self.A, x) + ops.matmul(self.B, u)
        self._numpy_only(ops)
        return np.asarray(self.sys.dynamics(0, x, u), dtype=float).reshape(-1)

    def _measure(self, x, ops):
        if self._linear:
            return ops.matmul(self.C, x)
        self._numpy_only(ops)
        return np.asarray(self.sys.output(0, x, np.zeros(self.n_u)), dtype=float).reshape(-1)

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
        Discrete-time (``dt=True`` or a sampling time), time invariant, no direct feedthrough.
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


def discretize(sys, dt: float, *, method: str = "rk4", substeps: int = 1,
               name: str | None = None):
    """A continuous-time python-control system sampled with the input held over each tick.

    ``x[k+1]`` integrates ``dx/dt = f(x, u[k])`` over ``dt`` with ``substeps`` classical
    Runge-Kutta 4 (or explicit Euler) steps; the output function is the system's.  For a
    linear system ``control.sample_system(sys, dt)`` is exact and preferable.

    Parameters
    ----------
    sys : control.NonlinearIOSystem or StateSpace
        Continuous-time, time invariant.
    dt : float
        Sampling time (> 0).
    method : {"rk4", "euler"}
        Integration scheme.
    substeps : int
        Integration steps per tick.
    name : str, optional
        Name of the sampled system (default ``sys.name + "$sampled"``).

    Returns
    -------
    control.NonlinearIOSystem

    Examples
    --------
    >>> import numpy as np, control
    >>> ct = control.ss([[-1.0]], [[1.0]], [[1.0]], 0)
    >>> d = discretize(ct, 0.1, substeps=2)
    >>> exact = control.sample_system(ct, 0.1)
    >>> bool(abs(d.dynamics(0, [1.0], [0.5])[0] - (exact.A @ [1.0] + exact.B @ [0.5])[0]) < 1e-8)
    True
    """
    import control

    dt = check_real("dt", dt, low=0.0, low_open=True)
    check_choice("method", method, METHODS)
    substeps = check_int("substeps", substeps, low=1)
    if sys.dt is None or sys.dt is True or sys.dt != 0:
        raise ValueError(f"system {sys.name!r} has dt={sys.dt}: discretize takes a "
                         "continuous-time system (dt=0)")
    h = dt / substeps

    def f(x, u):
        return np.asarray(sys.dynamics(0, x, u), dtype=float).reshape(-1)

    def update(t, x, u, params):
        x = np.asarray(x, dtype=float)
        for _ in range(substeps):
            if method == "euler":
                x = x + h * f(x, u)
            else:
                k1 = f(x, u)
                k2 = f(x + 0.5 * h * k1, u)
                k3 = f(x + 0.5 * h * k2, u)
                k4 = f(x + h * k3, u)
                x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        return x

    def output(t, x, u, params):
        return np.asarray(sys.output(0, x, u), dtype=float).reshape(-1)

    return control.nlsys(update, output, inputs=sys.input_labels, outputs=sys.output_labels,
                         states=sys.state_labels, dt=dt, name=name or f"{sys.name}$sampled")
