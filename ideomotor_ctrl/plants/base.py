"""The plant contract: discrete-time equations without direct feedthrough, input limits, a
default initial state and an optional affine scaling.

A plant subclasses :class:`Plant` and writes its equations once, in :meth:`Plant._dynamics` and
:meth:`Plant._measure`, against an ``ops`` namespace (:mod:`ideomotor_ctrl.ops`).  The same code
then runs on numpy arrays (``simulate``, python-control) and on CasADi symbols (the NMPC's
prediction model, :mod:`ideomotor_ctrl.plants.casadi_form`).

Tick convention: at tick ``k`` the plant shows ``y[k] = output(x[k])``, the
controller answers ``u[k]``, and ``x[k+1] = update(x[k], u[k])``.  :meth:`Plant.update` clips
``u`` to ``[u_min, u_max]`` before the equations see it, so the limits hold in every form.

Time.  The package's plants are time invariant.  A plant whose equations read the time (a
wrapped python-control system may) sets ``time_varying = True`` and takes ``t`` as a keyword of
``_dynamics`` and ``_measure``; ``simulate`` and the python-control adapter then give it
``t = k dt`` at tick ``k``, as ``control.input_output_response`` does.

Examples
--------
>>> import ideomotor_ctrl as ic
>>> plant = ic.plants.make("linear-oscillator")
>>> x1 = plant.update(plant.x0, [1.0])
>>> plant.output(x1).shape
(1,)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ops import NUMPY
from ..validation import check_array, check_plant


@dataclass(frozen=True)
class Scaling:
    """Affine map between physical signals and the normalised ones a controller sees.

    ``y_norm = (y - y_offset) / y_scale`` and ``u = u_offset + u_scale * u_norm``.  The
    reference is in the units of ``y`` and is normalised like it.

    Examples
    --------
    >>> s = Scaling(y_offset=[30.0], y_scale=[5.0], u_offset=[6.0], u_scale=[4.0])
    >>> float(s.normalise_y([35.0])[0]), float(s.physical_u([0.5])[0])
    (1.0, 8.0)
    """

    y_offset: np.ndarray
    y_scale: np.ndarray
    u_offset: np.ndarray
    u_scale: np.ndarray

    def __post_init__(self):
        for name in ("y_offset", "y_scale", "u_offset", "u_scale"):
            arr = check_array(name, np.atleast_1d(getattr(self, name)))
            if name.endswith("scale") and np.any(arr == 0):
                raise ValueError(f"{name}={arr} has a zero entry: scales must be non-zero")
            object.__setattr__(self, name, arr)

    @classmethod
    def identity(cls, n_y: int, n_u: int) -> Scaling:
        """The scaling that changes nothing."""
        return cls(np.zeros(n_y), np.ones(n_y), np.zeros(n_u), np.ones(n_u))

    def normalise_y(self, y):
        """Physical measurement (or reference) to normalised."""
        return (np.asarray(y, dtype=float) - self.y_offset) / self.y_scale

    def physical_y(self, y_norm):
        """Normalised measurement (or reference) to physical."""
        return self.y_offset + self.y_scale * np.asarray(y_norm, dtype=float)

    def physical_u(self, u_norm):
        """Normalised action to physical."""
        return self.u_offset + self.u_scale * np.asarray(u_norm, dtype=float)

    def normalise_u(self, u):
        """Physical action to normalised."""
        return (np.asarray(u, dtype=float) - self.u_offset) / self.u_scale

    @property
    def is_identity(self) -> bool:
        """True when the scaling changes nothing."""
        return bool(
            np.all(self.y_offset == 0)
            and np.all(self.y_scale == 1)
            and np.all(self.u_offset == 0)
            and np.all(self.u_scale == 1)
        )


def rk4(rate, x, u, step: float, substeps: int, clip=None):
    """``substeps`` classical Runge-Kutta 4 steps of ``dx/dt = rate(x, u)``, ``u`` held, each
    followed by ``clip(x)`` where given (a level that cannot go below 0, say).

    Written with arithmetic only, so it runs on numpy arrays and on CasADi symbols alike (the
    one integrator of the plants that have no closed form).

    Examples
    --------
    >>> import numpy as np
    >>> x = rk4(lambda x, u: -x, np.array([1.0]), None, 0.1, 10)
    >>> bool(abs(x[0] - np.exp(-1.0)) < 1e-6)
    True
    """
    for _ in range(substeps):
        k1 = rate(x, u)
        k2 = rate(x + 0.5 * step * k1, u)
        k3 = rate(x + 0.5 * step * k2, u)
        k4 = rate(x + step * k3, u)
        x = x + (step / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if clip is not None:
            x = clip(x)
    return x


def _limit(name: str, value, n_u: int, default: float) -> np.ndarray:
    """An input limit as ``n_u`` floats: none (``default``), one for all inputs, or one each."""
    if value is None:
        return np.full(n_u, default)
    arr = check_array(name, value, allow_inf=True)
    if arr.shape in ((), (1,)):
        return np.full(n_u, arr.reshape(-1)[0])
    if arr.shape != (n_u,):
        raise ValueError(f"{name} has shape {arr.shape}: the plant has {n_u} inputs; give one "
                         f"limit for all or one per input (shape ({n_u},))")
    return arr


class Plant:
    """A discrete-time plant without direct feedthrough.

    Subclasses set the sizes and names in ``__init__`` (calling :meth:`_setup`) and implement
    :meth:`_dynamics` and :meth:`_measure`.

    Attributes
    ----------
    name : str
        Registry or user name of the plant.
    dt : float or True
        Sampling time in seconds, or ``True`` for an unspecified one (python-control).
    x0 : ndarray
        Default initial state.
    u_min, u_max : ndarray
        Input limits (physical units), ``-inf``/``inf`` where there are none.
    scaling : Scaling
        Map to the normalised signals a controller sees.
    time_varying : bool
        Whether the equations read the time ``t`` (default False).
    input_labels, output_labels : list of str
        What each action and measurement is, with its unit, for plots (default: the names).

    Examples
    --------
    >>> import numpy as np, ideomotor_ctrl as ic
    >>> plant = ic.plants.make("linear-oscillator")
    >>> x = plant.update(plant.x0, np.array([0.5]))  # one tick of the dynamics
    >>> plant.output(x).shape, plant.n_u, plant.n_y
    ((1,), 1, 1)
    """

    time_varying: bool = False

    def _setup(
        self,
        *,
        name: str,
        x0,
        n_u: int,
        n_y: int,
        dt: float | bool = True,
        u_min=None,
        u_max=None,
        scaling: Scaling | None = None,
        state_names: list[str] | None = None,
        input_names: list[str] | None = None,
        output_names: list[str] | None = None,
        input_labels: list[str] | None = None,
        output_labels: list[str] | None = None,
    ) -> None:
        if not isinstance(name, str):
            raise TypeError(f"name={name!r} must be a string (the plant's name), not "
                            f"{type(name).__name__}")
        self.name = name
        self.dt = dt
        self.x0 = check_array("x0", np.atleast_1d(x0))
        n_x = self.x0.size
        self.u_min = _limit("u_min", u_min, n_u, -np.inf)
        self.u_max = _limit("u_max", u_max, n_u, np.inf)
        if np.any(self.u_min > self.u_max):
            raise ValueError(f"u_min={self.u_min} exceeds u_max={self.u_max}: need u_min <= u_max")
        self.u_min.flags.writeable = self.u_max.flags.writeable = False  # _limited stays true
        self._limited = bool(np.isfinite(self.u_min).any() or np.isfinite(self.u_max).any())
        self.scaling = scaling if scaling is not None else Scaling.identity(n_y, n_u)
        self.state_names = state_names or [f"x[{i}]" for i in range(n_x)]
        self.input_names = input_names or [f"u[{i}]" for i in range(n_u)]
        self.output_names = output_names or [f"y[{i}]" for i in range(n_y)]
        self.input_labels = list(input_labels or self.input_names)
        self.output_labels = list(output_labels or self.output_names)

    # --- sizes ------------------------------------------------------------------------------
    @property
    def n_x(self) -> int:
        """Number of states."""
        return int(self.x0.size)

    @property
    def n_u(self) -> int:
        """Number of inputs (actions)."""
        return int(self.u_min.size)

    @property
    def n_y(self) -> int:
        """Number of outputs (measurements)."""
        return len(self.output_names)

    # --- equations --------------------------------------------------------------------------
    def _dynamics(self, x, u, ops):
        raise NotImplementedError

    def _measure(self, x, ops):
        raise NotImplementedError

    def saturate(self, u, ops=NUMPY):
        """Clip ``u`` to the input limits."""
        if not self._limited:  # checked once: two numpy reductions a tick cost more than the plant
            return u
        return ops.clip(u, self.u_min, self.u_max)

    def update(self, x, u, ops=NUMPY, t: float = 0.0):
        """Next state ``x[k+1]`` from ``x[k]`` and ``u[k]`` (clipped to the limits); ``t`` is
        the time of tick ``k``, read by a time-varying plant only."""
        if self.time_varying:
            return self._dynamics(x, self.saturate(u, ops), ops, t=t)
        return self._dynamics(x, self.saturate(u, ops), ops)

    def output(self, x, ops=NUMPY, t: float = 0.0):
        """Measurement ``y[k]`` of state ``x[k]`` (no direct feedthrough) at time ``t``."""
        if self.time_varying:
            return self._measure(x, ops, t=t)
        return self._measure(x, ops)

    def to_iosystem(self, name: str | None = None, **kwargs):
        """This plant as a python-control ``NonlinearIOSystem``
        (:func:`ideomotor_ctrl.iosys.plant_iosystem`)."""
        from ..iosys import plant_iosystem

        return plant_iosystem(self, name=name, **kwargs)

    def free_response(self, steps: int, u=None, x0=None) -> tuple[np.ndarray, np.ndarray]:
        """Run the plant open loop for ``steps`` ticks with a constant input (default 0).

        Returns the state and output trajectories, shapes ``(steps, n_x)`` and ``(steps, n_y)``;
        a time-varying plant runs from ``t = 0`` on.

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> xs, ys = ic.plants.make("linear-oscillator").free_response(3, u=1.0)
        >>> ys.shape
        (3, 1)
        """
        x = self.x0.copy() if x0 is None else np.asarray(x0, dtype=float)
        u = np.zeros(self.n_u) if u is None else np.broadcast_to(np.asarray(u, float), (self.n_u,))
        tick = 1.0 if self.dt is True else float(self.dt)
        xs = np.empty((steps, self.n_x))
        ys = np.empty((steps, self.n_y))
        timed = {"t": 0.0} if self.time_varying else {}
        for k in range(steps):
            if timed:
                timed["t"] = k * tick
            xs[k] = x
            ys[k] = self.output(x, **timed)
            x = self.update(x, u, **timed)
        return xs, ys


class InputDelay(Plant):
    """Delay the input of any plant by ``delay`` ticks: ``x[k+1] = f(x[k], u[k - delay])``.

    The state is the wrapped plant's state followed by the ``delay`` most recent inputs (newest
    first), zeros before the start, so the wrapper stays a plain discrete-time system.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> p = ic.plants.InputDelay(ic.plants.make("linear-oscillator"), delay=3)
    >>> p.n_x
    5
    """

    def __init__(self, plant: Plant, delay: int, *, name: str | None = None):
        from ..validation import check_int

        check_plant("plant", plant)
        self.inner = plant
        self.delay = check_int("delay", delay, low=0)
        x0 = np.concatenate([plant.x0, np.zeros(self.delay * plant.n_u)])
        self._setup(
            name=name or f"{plant.name}+delay{self.delay}",
            x0=x0,
            n_u=plant.n_u,
            n_y=plant.n_y,
            dt=plant.dt,
            u_min=plant.u_min,
            u_max=plant.u_max,
            scaling=plant.scaling,
            state_names=plant.state_names
            + [f"u_past[{i}][{j}]" for i in range(1, self.delay + 1) for j in range(plant.n_u)],
            input_names=plant.input_names,
            output_names=plant.output_names,
            input_labels=plant.input_labels,
            output_labels=plant.output_labels,
        )

    @property
    def time_varying(self) -> bool:
        """The wrapped plant's."""
        return self.inner.time_varying

    def _dynamics(self, x, u, ops, t: float = 0.0):
        n, m, d = self.inner.n_x, self.inner.n_u, self.delay
        if d == 0:
            return self.inner.update(x, u, ops, t=t)
        x_inner, past = x[:n], x[n:]
        applied = past[(d - 1) * m : d * m]
        parts = [self.inner.update(x_inner, applied, ops, t=t), u]
        if d > 1:
            parts.append(past[: (d - 1) * m])
        return ops.concat(parts)

    def _measure(self, x, ops, t: float = 0.0):
        return self.inner.output(x[: self.inner.n_x], ops, t=t)


class StateOutput(Plant):
    """Measure any plant's full state besides its outputs: ``y = [h(x), x]``.

    For diagnosis and teaching: what a controller does when it sees everything (give it
    ``controlled`` = the indices of the plant's own outputs, ``range(plant.n_y)``).  The
    dynamics, limits and the outputs' scaling are the wrapped plant's; the states are measured
    as they are.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> p = ic.plants.StateOutput(ic.plants.make("rnn-converging", seed=0))
    >>> p.n_y, p.output_names[:3]
    (6, ['y[0]', 'x[0]', 'x[1]'])
    """

    def __init__(self, plant: Plant, *, name: str | None = None):
        check_plant("plant", plant)
        self.inner = plant
        s = plant.scaling
        self._setup(
            name=name or f"{plant.name}+state",
            x0=plant.x0.copy(),
            n_u=plant.n_u,
            n_y=plant.n_y + plant.n_x,
            dt=plant.dt,
            u_min=plant.u_min,
            u_max=plant.u_max,
            scaling=Scaling(y_offset=np.concatenate([s.y_offset, np.zeros(plant.n_x)]),
                            y_scale=np.concatenate([s.y_scale, np.ones(plant.n_x)]),
                            u_offset=s.u_offset, u_scale=s.u_scale),
            state_names=plant.state_names,
            input_names=plant.input_names,
            output_names=plant.output_names + plant.state_names,
            input_labels=plant.input_labels,
            output_labels=plant.output_labels + plant.state_names,
        )

    @property
    def time_varying(self) -> bool:
        """The wrapped plant's."""
        return self.inner.time_varying

    def _dynamics(self, x, u, ops, t: float = 0.0):
        return self.inner.update(x, u, ops, t=t)

    def _measure(self, x, ops, t: float = 0.0):
        return ops.concat([self.inner.output(x, ops, t=t), x])
