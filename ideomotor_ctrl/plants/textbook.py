"""Textbook plants of ordinary control tasks, in physical units and with input limits.

Each linear plant is a continuous transfer function ``G(s)`` from the action ``u`` to the
output ``y``, sampled with a zero-order hold (exact for an action held over a tick, the
matrix exponential of the state-space form); times are in seconds:

===========================  =======================================  ========================
registry name                ``G(s)``                                 defaults
===========================  =======================================  ========================
``first-order-lag``          ``K / (T s + 1)``                        K 2, T 5 s
``second-order``             ``K w^2 / (s^2 + 2 z w s + w^2)``        K 1, w 1 rad/s, z 0.2
``integrator-lag``           ``K / (s (T s + 1))``                    K 0.5 1/s, T 2 s
``fopdt``                    ``K exp(-L s) / (T s + 1)``              K 2, T 5 s, L 1 s
``non-minimum-phase``        ``K (1 - a s) / ((T1 s + 1)(T2 s + 1))`` K 1, a 1 s, T1 2, T2 0.5
``tank``                     nonlinear (:class:`PumpedTank`)          area 0.1 m^2
===========================  =======================================  ========================

The output is a voltage-like signal (V, ``output_labels``), the action a drive voltage
in V within ``[u_min, u_max]`` (default ``[-10, 10]`` V; the tank's pump ``[0, 10]`` V); the
sampling time ``dt`` is 0.1 s.  The scaling a controller sees maps the limits to ``[-1, 1]``
and leaves ``y`` as it is (the tank: ``(h - 0.5) / 0.25`` m).  The dead time of ``fopdt`` is
whole ticks of an :class:`~ideomotor_ctrl.plants.InputDelay` (``round(L / dt)``).

Examples
--------
>>> p = FirstOrderLag()
>>> round(float(p.steady_state(1.0)), 6)
2.0
>>> p.u_min.tolist(), p.u_max.tolist()
([-10.0], [10.0])
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from ..validation import check_int, check_real
from .base import InputDelay, Plant, Scaling, rk4


def zoh(A, B, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold sampling of ``dx/dt = A x + B u`` over ``dt`` seconds: ``(Ad, Bd)``.

    Examples
    --------
    >>> Ad, Bd = zoh(np.array([[-1.0]]), np.array([[1.0]]), 1.0)
    >>> round(float(Ad[0, 0]), 6), round(float(Bd[0, 0]), 6)
    (0.367879, 0.632121)
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.atleast_2d(np.asarray(B, dtype=float))
    n, m = A.shape[0], B.shape[1]
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = A, B
    e = expm(big * dt)
    return e[:n, :n], e[:n, n:]


class LinearPlant(Plant):
    """A continuous single-input single-output state-space plant sampled with a zero-order hold.

    Parameters
    ----------
    A, B, C : array_like
        Continuous ``dx/dt = A x + B u``, ``y = C x`` (no direct feedthrough).
    dt : float
        Sampling time in s, ``> 0``.
    u_min, u_max : float
        Action limits in V, ``u_min < u_max``; the scaling maps them to ``[-1, 1]``.
    name : str
        Name of the plant.
    y_offset, y_scale : float
        The output's scaling ``(y - y_offset) / y_scale``; defaults 0 and 1.

    Examples
    --------
    >>> p = LinearPlant([[-1.0]], [[1.0]], [[1.0]], dt=0.1, u_min=-1.0, u_max=1.0, name="lag")
    >>> p.n_x, p.dt
    (1, 0.1)
    """

    def __init__(self, A, B, C, *, dt: float, u_min: float, u_max: float, name: str,
                 y_offset: float = 0.0, y_scale: float = 1.0):
        self.dt_s = check_real("dt", dt, low=0.0, low_open=True)
        lo = check_real("u_min", u_min)
        hi = check_real("u_max", u_max)
        if not lo < hi:
            raise ValueError(f"u_min={lo} and u_max={hi}: need u_min < u_max")
        self.A_c = np.atleast_2d(np.asarray(A, dtype=float))
        self.B_c = np.atleast_2d(np.asarray(B, dtype=float))
        self.C = np.atleast_2d(np.asarray(C, dtype=float))
        self.Ad, self.Bd = zoh(self.A_c, self.B_c, self.dt_s)
        mid, half = (lo + hi) / 2.0, (hi - lo) / 2.0
        self._setup(name=name, x0=np.zeros(self.A_c.shape[0]), n_u=1, n_y=1, dt=self.dt_s,
                    u_min=lo, u_max=hi,
                    scaling=Scaling([y_offset], [y_scale], [mid], [half]),
                    input_labels=["drive voltage (V)"], output_labels=["output y (V)"])

    def steady_state(self, u: float) -> float:
        """Output at rest under the constant action ``u`` (``-C A^-1 B u``; a stable plant)."""
        return float((-self.C @ np.linalg.solve(self.A_c, self.B_c) * u)[0, 0])

    def _dynamics(self, x, u, ops):
        return ops.matmul(self.Ad, x) + ops.matmul(self.Bd, u)

    def _measure(self, x, ops):
        return ops.matmul(self.C, x)


def _gain(value: float, name: str = "gain") -> float:
    g = check_real(name, value)
    if g == 0:
        raise ValueError(f"{name}={value!r} is zero: the plant must respond to its action")
    return g


def _positive(name: str, value: float) -> float:
    return check_real(name, value, low=0.0, low_open=True)


class FirstOrderLag(LinearPlant):
    """``G(s) = K / (T s + 1)``: ``T dy/dt = -y + K u``.

    Parameters
    ----------
    gain : float
        Static gain ``K`` (output units per V), non-zero; default 2.
    time_constant : float
        ``T`` in s, ``> 0``; default 5.
    dt, u_min, u_max, name
        As :class:`LinearPlant` (defaults 0.1 s, -10 V, 10 V).

    Examples
    --------
    >>> FirstOrderLag(gain=1.0, time_constant=1.0, dt=1.0).Ad.round(4).tolist()
    [[0.3679]]
    """

    def __init__(self, gain: float = 2.0, time_constant: float = 5.0, *, dt: float = 0.1,
                 u_min: float = -10.0, u_max: float = 10.0, name: str = "first-order-lag"):
        self.gain = _gain(gain)
        self.time_constant = _positive("time_constant", time_constant)
        T = self.time_constant
        super().__init__([[-1.0 / T]], [[self.gain / T]], [[1.0]], dt=dt, u_min=u_min,
                         u_max=u_max, name=name)


class SecondOrder(LinearPlant):
    """``G(s) = K w^2 / (s^2 + 2 z w s + w^2)``, underdamped for ``z < 1``; state ``[y, dy/dt]``.

    Parameters
    ----------
    gain : float
        ``K``, non-zero; default 1.
    omega : float
        Natural frequency ``w`` in rad/s, ``> 0``; default 1.
    zeta : float
        Damping ratio ``z``, ``> 0``; default 0.2 (overshoot 53 %).
    dt, u_min, u_max, name
        As :class:`LinearPlant`.

    Examples
    --------
    >>> SecondOrder().n_x
    2
    """

    def __init__(self, gain: float = 1.0, omega: float = 1.0, zeta: float = 0.2, *,
                 dt: float = 0.1, u_min: float = -10.0, u_max: float = 10.0,
                 name: str = "second-order"):
        self.gain = _gain(gain)
        self.omega = _positive("omega", omega)
        self.zeta = _positive("zeta", zeta)
        w, z = self.omega, self.zeta
        super().__init__([[0.0, 1.0], [-w * w, -2 * z * w]], [[0.0], [self.gain * w * w]],
                         [[1.0, 0.0]], dt=dt, u_min=u_min, u_max=u_max, name=name)


class IntegratorLag(LinearPlant):
    """``G(s) = K / (s (T s + 1))``: ``dy/dt = v``, ``T dv/dt = -v + K u``; no steady state.

    Parameters
    ----------
    gain : float
        ``K`` in output units per V s, non-zero; default 0.5.
    time_constant : float
        ``T`` in s, ``> 0``; default 2.
    dt, u_min, u_max, name
        As :class:`LinearPlant`.

    Examples
    --------
    >>> IntegratorLag().n_x
    2
    """

    def __init__(self, gain: float = 0.5, time_constant: float = 2.0, *, dt: float = 0.1,
                 u_min: float = -10.0, u_max: float = 10.0, name: str = "integrator-lag"):
        self.gain = _gain(gain)
        self.time_constant = _positive("time_constant", time_constant)
        T = self.time_constant
        super().__init__([[0.0, 1.0], [0.0, -1.0 / T]], [[0.0], [self.gain / T]],
                         [[1.0, 0.0]], dt=dt, u_min=u_min, u_max=u_max, name=name)


class NonMinimumPhase(LinearPlant):
    """``G(s) = K (1 - a s) / ((T1 s + 1)(T2 s + 1))``: a right-half-plane zero at ``1/a``, so
    a step first moves the output the wrong way.

    Parameters
    ----------
    gain : float
        ``K``, non-zero; default 1.
    zero_time : float
        ``a`` in s, ``> 0``; default 1.
    t1, t2 : float
        Time constants in s, ``> 0``; defaults 2 and 0.5.
    dt, u_min, u_max, name
        As :class:`LinearPlant`.

    Examples
    --------
    >>> round(NonMinimumPhase().steady_state(1.0), 6)
    1.0
    """

    def __init__(self, gain: float = 1.0, zero_time: float = 1.0, t1: float = 2.0,
                 t2: float = 0.5, *, dt: float = 0.1, u_min: float = -10.0,
                 u_max: float = 10.0, name: str = "non-minimum-phase"):
        self.gain = _gain(gain)
        self.zero_time = _positive("zero_time", zero_time)
        self.t1 = _positive("t1", t1)
        self.t2 = _positive("t2", t2)
        a, p = self.zero_time, self.t1 * self.t2
        s1 = self.t1 + self.t2
        # Controllable canonical form of K (1 - a s) / (p s^2 + s1 s + 1).
        A = [[0.0, 1.0], [-1.0 / p, -s1 / p]]
        B = [[0.0], [1.0 / p]]
        C = [[self.gain, -self.gain * a]]
        super().__init__(A, B, C, dt=dt, u_min=u_min, u_max=u_max, name=name)


def fopdt(gain: float = 2.0, time_constant: float = 5.0, dead_time: float = 1.0, *,
          dt: float = 0.1, u_min: float = -10.0, u_max: float = 10.0,
          name: str = "fopdt") -> InputDelay:
    """First order plus dead time ``K exp(-L s) / (T s + 1)``: a :class:`FirstOrderLag` behind
    an :class:`~ideomotor_ctrl.plants.InputDelay` of ``round(L / dt)`` ticks.

    Parameters
    ----------
    gain, time_constant : float
        As :class:`FirstOrderLag` (defaults 2 and 5 s).
    dead_time : float
        ``L`` in s, ``>= 0`` (rounded to whole ticks); default 1.
    dt, u_min, u_max, name
        As :class:`LinearPlant`.

    Examples
    --------
    >>> fopdt().delay
    10
    """
    lag = FirstOrderLag(gain, time_constant, dt=dt, u_min=u_min, u_max=u_max, name=name)
    L = check_real("dead_time", dead_time, low=0.0)
    return InputDelay(lag, delay=int(round(L / lag.dt_s)), name=name)


class PumpedTank(Plant):
    """A tank filled by a pump that saturates and emptied through an orifice (Torricelli)::

        area dh/dt = q_max tanh(u / u_half) - c_out sqrt(h),   h >= 0

    ``h`` the level in m (the output), ``u`` the pump voltage in V within ``[0, u_max]``,
    ``q_max`` the pump's largest flow in m^3/s, ``c_out`` the orifice coefficient in
    m^2.5/s.  The equation is integrated by ``substeps`` classical Runge-Kutta steps per tick,
    the action held; the level is kept at or above 0.  Steady state:
    ``h = (q_max tanh(u / u_half) / c_out)^2``.

    Parameters
    ----------
    area : float
        Cross-section in m^2, ``> 0``; default 0.1.
    q_max : float
        Pump saturation flow in m^3/s, ``> 0``; default 0.01.
    u_half : float
        Voltage scale of the pump's saturation in V, ``> 0``; default 5.
    c_out : float
        Outflow coefficient, ``> 0``; default 0.01 (1 m at full pump).
    h0 : float
        Initial level in m, ``>= 0``; default 0.5.
    u_max : float
        Largest pump voltage in V, ``> 0``; default 10.
    dt : float
        Sampling time in s, ``> 0``; default 0.1.
    substeps : int
        Runge-Kutta steps per tick, ``>= 1``; default 4.
    name : str
        Name of the plant.

    Examples
    --------
    >>> p = PumpedTank()
    >>> round(p.steady_state(10.0), 4)
    0.9293
    """

    def __init__(self, area: float = 0.1, q_max: float = 0.01, u_half: float = 5.0,
                 c_out: float = 0.01, h0: float = 0.5, *, u_max: float = 10.0, dt: float = 0.1,
                 substeps: int = 4, name: str = "tank"):
        self.area = _positive("area", area)
        self.q_max = _positive("q_max", q_max)
        self.u_half = _positive("u_half", u_half)
        self.c_out = _positive("c_out", c_out)
        self.h0 = check_real("h0", h0, low=0.0)
        top = _positive("u_max", u_max)
        self.dt_s = _positive("dt", dt)
        self.substeps = check_int("substeps", substeps, low=1)
        self._setup(name=name, x0=[self.h0], n_u=1, n_y=1, dt=self.dt_s, u_min=0.0, u_max=top,
                    scaling=Scaling([0.5], [0.25], [top / 2.0], [top / 2.0]),
                    state_names=["h"], input_names=["pump voltage"], output_names=["level"],
                    input_labels=["pump voltage (V)"], output_labels=["level (m)"])

    def steady_state(self, u: float) -> float:
        """Level in m at rest under the constant pump voltage ``u``."""
        return float((self.q_max * np.tanh(u / self.u_half) / self.c_out) ** 2)

    def _rate(self, h, inflow, ops):
        return (inflow - self.c_out * ops.sqrt(ops.fmax(h, 0.0))) / self.area

    def _dynamics(self, x, u, ops):
        inflow = self.q_max * ops.tanh(u / self.u_half)  # the action is held over the tick
        return rk4(lambda h, q: self._rate(h, q, ops), x, inflow, self.dt_s / self.substeps,
                   self.substeps, clip=lambda h: ops.fmax(h, 0.0))

    def _measure(self, x, ops):
        return x[0:1]


__all__ = ["FirstOrderLag", "IntegratorLag", "LinearPlant", "NonMinimumPhase", "PumpedTank",
           "SecondOrder", "fopdt", "zoh"]
