"""The heating tank with a plug-flow pipe (after Waegeman et al. 2012, reused by the paper).

Cold water (``T_in``) flows at ``q`` into a well-mixed tank of volume ``V`` heated at constant
power ``P``; the warm water leaves through a pipe of volume ``V_pipe`` and its temperature is
measured at the pipe's end::

    V dT/dt = q (T_in - T) + P / (rho c)
    y(t)    = T(t - d(t)),  with  integral_{t-d}^{t} q(s) ds = V_pipe

More flow means colder water but a shorter transport delay: the delay follows the action.  The
paper only cites Waegeman et al. for this plant, so the parameters are ours (table below), not
necessarily the original's.

Model (ours, documented)
------------------------
The flow is held constant over a tick (zero-order hold, ``dt = 2 s``).  Both parts are exact for
such a flow, so the discrete plant has no discretisation error at all:

- Tank: with ``q`` constant the tank relaxes exponentially to
  ``T_ss(q) = T_in + 60 P / (rho c q)`` (``q`` in L/min) with time constant ``60 V / q``
  seconds, so ``T[k+1] = T_ss + (T[k] - T_ss) exp(-q dt / (60 V))``.
- Pipe (plug flow, volume based): the water leaving the pipe at ``t_k`` left the tank at the
  instant ``t*`` at which the volume pumped since then is ``V_pipe``.  Accumulating the volume of
  the past ticks backwards, ``A_m = sum_{j=m}^{k-1} q_j dt / 60``, ``t*`` lies in the tick ``m``
  at which ``A_m`` first reaches ``V_pipe``, at ``s = dt - 60 (V_pipe - A_{m+1}) / q_m`` into
  it, and ``y[k] = T(t*)`` is the tank's exact exponential solution from ``T[m]`` after ``s``
  seconds at flow ``q_m``.

State, a fixed-size vector so that the CasADi form (:mod:`.casadi_form`) is the same code:
``[T[k], T[k-1], ..., T[k-N], q[k-1], ..., q[k-N]]`` with ``N = history`` ticks, which must
cover the longest delay (``V_pipe`` at ``q_min``: 15 ticks with the defaults, so ``N = 16``).
The tick ``m`` is chosen without branches: with ``R_i = [A_i >= V_pipe]`` (``i = 0`` the last
tick, the oldest forced to 1) each past tick gets the weight ``R_i - R_{i-1}``, exactly one of
which is 1 (``ops.if_else``, which CasADi evaluates elementwise).

=========================  ==============  ===================================
parameter                  default         unit
=========================  ==============  ===================================
``volume`` (V)             10              L
``power`` (P)              5               kW
``rho_c`` (rho c)          4.186           kJ / (L K)
``t_in`` (T_in)            15              degC
``v_pipe`` (V_pipe)        1               L
``q_min``, ``q_max``       2, 10           L/min (the action, saturated at both ends)
``dt``                     2               s
``q0``                     6               L/min (initial steady state)
=========================  ==============  ===================================

Consequences (tested): steady state 50.8 degC at 2 L/min and 22.2 degC at 10 L/min; transport
delay 15 ticks at 2 L/min and 3 at 10 L/min; tank time constant ``V / q`` from 150 ticks down
to 30.  Signals: ``y`` in degC, ``u`` in L/min.  Scaling (for controllers): the paper feeds the
network ``(T - 30) / 5``; the flow is normalised as ``(q - 6) / 4``, so the limits 2 and 10 L/min
are -1 and 1.

Examples
--------
>>> p = HeatingTank()
>>> round(float(p.output(p.x0)[0]), 2), p.delay_ticks(2.0), p.delay_ticks(10.0)
(26.94, 15, 3)
"""

from __future__ import annotations

import math

import numpy as np

from ..validation import check_int, check_real
from .base import Plant, Scaling


class HeatingTank(Plant):
    """Heated, well-mixed tank followed by a plug-flow pipe; the action is the flow.

    Parameters
    ----------
    volume : float
        Tank volume ``V`` in L.
    power : float
        Heater power ``P`` in kW.
    rho_c : float
        Volumetric heat capacity of water in kJ/(L K).
    t_in : float
        Inflow temperature in degC.
    v_pipe : float
        Pipe volume in L.
    q_min, q_max : float
        Flow limits in L/min (``0 < q_min <= q_max``).
    dt : float
        Sampling time in s.
    q0 : float
        Flow of the initial steady state, L/min.
    history : int, optional
        Past ticks kept in the state; default the longest delay plus one.
    y_offset, y_scale, u_offset, u_scale : float
        The affine scaling (paper: ``(T - 30) / 5``; ours for the flow: ``(q - 6) / 4``).
    name : str
        Name of the plant.

    Examples
    --------
    >>> HeatingTank().n_x
    33
    """

    def __init__(self, volume: float = 10.0, power: float = 5.0, rho_c: float = 4.186,
                 t_in: float = 15.0, v_pipe: float = 1.0, q_min: float = 2.0,
                 q_max: float = 10.0, dt: float = 2.0, q0: float = 6.0, *,
                 history: int | None = None, y_offset: float = 30.0, y_scale: float = 5.0,
                 u_offset: float = 6.0, u_scale: float = 4.0, name: str = "heating-tank"):
        self.volume = check_real("volume", volume, low=0.0, low_open=True)
        self.power = check_real("power", power)
        self.rho_c = check_real("rho_c", rho_c, low=0.0, low_open=True)
        self.t_in = check_real("t_in", t_in)
        self.v_pipe = check_real("v_pipe", v_pipe, low=0.0, low_open=True)
        self.q_min = check_real("q_min", q_min, low=0.0, low_open=True)
        self.q_max = check_real("q_max", q_max, low=self.q_min)
        self.dt_s = check_real("dt", dt, low=0.0, low_open=True)
        self.q0 = check_real("q0", q0, low=self.q_min, high=self.q_max)
        longest = self.delay_ticks(self.q_min)
        if history is None:
            history = longest + 1
        self.history = check_int("history", history, low=longest + 1)
        n = self.history
        # Volume pumped since the start of past tick i (0 = the last one): cum = L q dt / 60.
        self._liters = self.dt_s / 60.0
        self._cum = np.tril(np.ones((n, n))) * self._liters
        T0 = self.steady_state(self.q0)
        x0 = np.concatenate([np.full(n + 1, T0), np.full(n, self.q0)])
        self._setup(
            name=name, x0=x0, n_u=1, n_y=1, dt=self.dt_s, u_min=self.q_min, u_max=self.q_max,
            scaling=Scaling([y_offset], [y_scale], [u_offset], [u_scale]),
            state_names=["T_tank"] + [f"T_tank[k-{i}]" for i in range(1, n + 1)]
            + [f"q[k-{i}]" for i in range(1, n + 1)],
            input_labels=["hot-water flow (L/min)"],
            output_labels=["outlet temperature (degC)"])

    # --- analytic facts ---------------------------------------------------------------------
    def steady_state(self, q: float) -> float:
        """Tank (and outlet) temperature in degC at constant flow ``q`` L/min."""
        return self.t_in + 60.0 * self.power / (self.rho_c * q)

    def time_constant(self, q: float) -> float:
        """Tank time constant ``V / q`` in seconds at flow ``q`` L/min."""
        return 60.0 * self.volume / q

    def delay_ticks(self, q: float) -> int:
        """Transport delay in whole ticks at constant flow ``q`` (``ceil(V_pipe / (q dt))``)."""
        return math.ceil(round(self.v_pipe / (q * self.dt_s / 60.0), 9))

    # --- equations (written against ops: numpy and CasADi) ----------------------------------
    def _relax(self, T, q, seconds, ops):
        """The tank's exact solution after ``seconds`` at constant flow ``q``."""
        T_ss = self.t_in + (60.0 * self.power / self.rho_c) / q
        return T_ss + (T - T_ss) * ops.exp(-q * seconds / (60.0 * self.volume))

    def _dynamics(self, x, u, ops):
        n = self.history
        q = u[0]
        T_next = self._relax(x[0], q, self.dt_s, ops)
        return ops.concat([T_next, x[0:n], q, x[n + 1 : 2 * n]])

    def _measure(self, x, ops):
        n = self.history
        T_past, q_past = x[1 : n + 1], x[n + 1 :]
        cum = ops.matmul(self._cum, q_past)  # A_i: volume pumped since the start of past tick i
        after = ops.concat([0.0, cum[0 : n - 1]])  # ... since its end
        s = ops.clip(self.dt_s - 60.0 * (self.v_pipe - after) / q_past, 0.0, self.dt_s)
        candidate = self._relax(T_past, q_past, s, ops)
        # The first past tick whose volume reaches V_pipe; the oldest one closes the chain.
        reached = ops.concat([ops.if_else(cum[0 : n - 1] >= self.v_pipe, 1.0, 0.0), 1.0])
        first = reached - ops.concat([0.0, reached[0 : n - 1]])
        return ops.concat([ops.matmul(first.T, candidate)])
