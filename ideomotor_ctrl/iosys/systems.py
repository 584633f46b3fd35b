"""A user's python-control system checked for use as a plant, a discretising wrapper for a
continuous-time one, and the PID's transfer function.

:func:`plant_system` is what :func:`ideomotor_ctrl.plants.from_iosystem` and
:func:`~ideomotor_ctrl.iosys.closed_loop` ask of a user's system: discrete time (``dt=True``
or a sampling time) and no direct feedthrough (at each tick the plant shows ``y[k]``
before the controller chooses ``u[k]``).  A continuous-time system is refused with what to do:
``control.sample_system(sys, Ts)`` for a linear one, :func:`discretize` for a nonlinear one.

Feedthrough is read from ``D`` for a linear system and probed for a nonlinear one: the output
function is evaluated at the initial state with ``u = 0`` and with ``n_u + 2`` random inputs of
scale 1 (fixed seed); any change of the output beyond ``1e-12`` relative means it depends on
``u``.  The probe can miss a dependence that vanishes near ``x0`` and ``|u| <= 3``; an output
function that does not read ``u`` is never refused.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import check_choice, check_int, check_real

METHODS = ("rk4", "euler")
"""Integration schemes of :func:`discretize`."""


@dataclass(frozen=True)
class PlantSystem:
    """A user's system accepted as a plant (:func:`plant_system`).

    Attributes
    ----------
    sys : control.InputOutputSystem
        The system (a transfer function converted to state space).
    dt : float or True
        Its sampling time.
    matrices : tuple of ndarray or None
        ``(A, B, C)`` of a linear system (its CasADi form exists), ``None`` for a nonlinear one.

    Examples
    --------
    >>> import control
    >>> plant_system(control.ss([[0.5]], [[1.0]], [[1.0]], 0, dt=0.1)).dt
    0.1
    """

    sys: object
    dt: float | bool
    matrices: tuple[np.ndarray, np.ndarray, np.ndarray] | None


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


def has_feedthrough(sys, x0) -> bool:
    """Whether the output of ``sys`` depends on its input at the same tick (see the module).

    Examples
    --------
    >>> import control
    >>> has_feedthrough(control.ss([[0.5]], [[1.0]], [[1.0]], [[0.2]], dt=True), [0.0])
    True
    """
    import control

    if isinstance(sys, control.StateSpace):
        return bool(np.any(np.asarray(sys.D) != 0))
    if getattr(sys, "outfcn", "absent") is None:
        return False
    x0 = np.asarray(x0, dtype=float)
    rng = np.random.default_rng(0)
    y0 = np.asarray(sys.output(0, x0, np.zeros(sys.ninputs)), dtype=float)
    for _ in range(sys.ninputs + 2):
        y = np.asarray(sys.output(0, x0, rng.normal(size=sys.ninputs)), dtype=float)
        if np.any(np.abs(y - y0) > 1e-12 * (1.0 + np.abs(y0))):
            return True
    return False


def is_iosystem(obj) -> bool:
    """Whether ``obj`` is a python-control system.

    Examples
    --------
    >>> is_iosystem(3.0)
    False
    """
    import control

    return isinstance(obj, control.InputOutputSystem)


def plant_system(sys, x0=None) -> PlantSystem:
    """Check that ``sys`` can be a plant: discrete time, at least one input and one output, no
    direct feedthrough at ``x0`` (default zeros); a ``ValueError`` naming the system otherwise.

    Examples
    --------
    >>> import control
    >>> checked = plant_system(control.tf([1.0], [1.0, -0.5], True))
    >>> checked.dt, [m.shape for m in checked.matrices]
    (True, [(1, 1), (1, 1), (1, 1)])
    """
    import control

    if not is_iosystem(sys):
        raise ValueError(f"sys={sys!r} is not a python-control system")
    if isinstance(sys, control.TransferFunction):
        sys = control.ss(sys)
    label = repr(sys.name)
    dt = _discrete_dt(sys, label)
    if sys.ninputs < 1 or sys.noutputs < 1:
        raise ValueError(f"system {label} has {sys.ninputs} inputs and {sys.noutputs} "
                         "outputs: a plant needs at least one of each")
    x0 = np.zeros(sys.nstates) if x0 is None else np.atleast_1d(np.asarray(x0, float))
    if x0.shape != (sys.nstates,):
        raise ValueError(f"x0 has shape {x0.shape}: system {label} has {sys.nstates} states")
    if has_feedthrough(sys, x0):
        raise ValueError(
            f"system {label} has direct feedthrough (its output {sys.output_labels} depends "
            f"on its input {sys.input_labels} at the same tick): a plant shows y[k] before "
            "u[k] is chosen. Move the feedthrough into the state (delay the output one "
            "tick, e.g. with a state holding the last output) or into the controller")
    matrices = None
    if isinstance(sys, control.StateSpace):
        matrices = tuple(np.asarray(m, float) for m in (sys.A, sys.B, sys.C))
    return PlantSystem(sys=sys, dt=dt, matrices=matrices)


def discretize(sys, dt: float, *, method: str = "rk4", substeps: int = 1,
               name: str | None = None):
    """A continuous-time python-control system sampled with the input held over each tick.

    ``x[k+1]`` integrates ``dx/dt = f(t, x, u[k])`` from ``t`` to ``t + dt`` with ``substeps``
    classical Runge-Kutta 4 (or explicit Euler) steps; the output function is the system's.  For a
    linear system ``control.sample_system(sys, dt)`` is exact and preferable.

    Parameters
    ----------
    sys : control.NonlinearIOSystem, StateSpace or TransferFunction
        Continuous-time (a transfer function is converted to state space).  Its ``params``
        are the sampled system's, and a run's ``params`` reach its functions.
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

    if not is_iosystem(sys):
        raise TypeError(f"sys={sys!r} ({type(sys).__name__}) is not a python-control system: "
                        "give a continuous-time control.NonlinearIOSystem, StateSpace or "
                        "TransferFunction")
    if isinstance(sys, control.TransferFunction):
        sys = control.ss(sys)
    _check_name(name)
    dt = check_real("dt", dt, low=0.0, low_open=True)
    check_choice("method", method, METHODS)
    substeps = check_int("substeps", substeps, low=1)
    if sys.dt is None or sys.dt is True or sys.dt != 0:
        raise ValueError(f"system {sys.name!r} has dt={sys.dt}: discretize takes a "
                         "continuous-time system (dt=0)")
    h = dt / substeps

    # a linear system has no params (python-control warns when given some)
    linear = isinstance(sys, control.StateSpace)

    def update(t, x, u, params):
        # ``params``: the sampled system's (a copy of ``sys.params``) updated by the run's
        extra = () if linear else (params,)

        def f(s, x):
            return np.asarray(sys.dynamics(s, x, u, *extra), dtype=float).reshape(-1)

        x = np.asarray(x, dtype=float)
        for i in range(substeps):
            s = t + i * h
            if method == "euler":
                x = x + h * f(s, x)
            else:
                k1 = f(s, x)
                k2 = f(s + 0.5 * h, x + 0.5 * h * k1)
                k3 = f(s + 0.5 * h, x + 0.5 * h * k2)
                k4 = f(s + h, x + h * k3)
                x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        return x

    def output(t, x, u, params):
        return np.asarray(sys.output(t, x, u, *(() if linear else (params,))),
                          dtype=float).reshape(-1)

    return control.nlsys(update, output, inputs=sys.input_labels, outputs=sys.output_labels,
                         states=sys.state_labels, dt=dt, name=name or f"{sys.name}$sampled",
                         params={} if linear else dict(sys.params))


def _check_name(name) -> None:
    if name is not None and not isinstance(name, str):
        raise TypeError(f"name={name!r} must be a string (the system's name) or None, not "
                        f"{type(name).__name__}")


def check_timebase(name: str, dt) -> float | bool:
    """Return ``dt`` if it is a discrete timebase: ``True`` (unspecified sampling time) or a
    finite sampling time above 0; ``0`` (continuous time), ``None``, NaN and the rest are a
    ``ValueError`` naming ``name``.

    Examples
    --------
    >>> check_timebase("dt", True), check_timebase("dt", 0.1)
    (True, 0.1)
    >>> check_timebase("dt", 0)
    Traceback (most recent call last):
    ...
    ValueError: dt=0 is not a discrete timebase: allowed True (unspecified sampling time) or \
a finite sampling time > 0
    """
    if dt is True:
        return True
    ok = not isinstance(dt, bool | str | bytes) and dt is not None
    if ok:
        try:
            v = float(dt)
        except (TypeError, ValueError):
            ok = False
        else:
            ok = np.isfinite(v) and v > 0
    if not ok:
        raise ValueError(f"{name}={dt!r} is not a discrete timebase: allowed True (unspecified "
                         "sampling time) or a finite sampling time > 0")
    return dt


def pid_transfer_function(kp: float, ki: float, kd: float, tf: float, dt: float,
                          direction: int = 1):
    """``C(z) = s (kp + ki h / (z - 1) + kd (z - 1) / ((tf + h) z - tf))``, ``h = dt``, ``s =
    direction``: the discrete PID of :class:`~ideomotor_ctrl.controllers.pid.PID` as a
    python-control transfer function.

    Examples
    --------
    >>> C = pid_transfer_function(1.0, 0.5, 0.2, 0.1, 1.0)
    >>> C.dt
    1.0
    """
    import control

    z = control.tf([1.0, 0.0], [1.0], dt)
    return direction * (kp + ki * dt / (z - 1) + kd * (z - 1) / ((tf + dt) * z - tf))
