"""A discrete PID controller: parallel form, derivative on the measurement with a first-order
filter, output limits, anti-windup and set-point weighting.

The algorithm is the computer implementation of Astrom and Hagglund (*Advanced PID Control*,
ISA 2006, section 13.4, and *PID Controllers*, 1995, section 3.7), in parallel gains, with the
sampling period ``h`` (``dt``)::

    P[k] = kp (b r[k] - y[k])                                   set-point weight b
    D[k] = Tf/(Tf+h) D[k-1] + kd/(Tf+h) (yd[k] - yd[k-1]),  yd = c r - y
    v[k] = u0 + s (P[k] + I[k] + D[k])                           s = direction (+1 or -1)
    u[k] = clip(v[k], u_min, u_max)
    I[k+1] = I[k] + ki h e[k] + (h/Tt) s (u[k] - v[k])           e = r - y (back-calculation)

``c = 0`` (the default) puts the derivative on the measurement only, so a step of ``r`` gives no
derivative kick; the derivative filter is backward Euler (stable for every ``Tf >= 0``), the
integral forward Euler.  With ``b = c = 1``, no limits and ``s = 1`` the controller is the linear
system ``u = u0 + C(z) e`` with

    C(z) = kp + ki h / (z - 1) + kd (z - 1) / ((Tf + h) z - Tf),

which the tests check against python-control's response of that transfer function.

Anti-windup (``anti_windup``): ``"back-calculation"`` (tracking time constant ``Tt``, default
``sqrt(Ti Td)`` or ``Ti`` when there is no derivative, Astrom-Hagglund's rule of thumb),
``"conditional"`` (the integral is frozen while the output is saturated and the error would drive
it further into saturation), or ``"none"``.

The PID is single-input single-output and works in the signals ``simulate`` gives it (the
plant's normalised units); ``u_min``/``u_max`` are in those units too
(:func:`~ideomotor_ctrl.protocols.normalised_limits` gives a plant's; the tunings of
:mod:`ideomotor_ctrl.procedures.pid_tuning` set them).
"""

from __future__ import annotations

import math

import numpy as np

from ..state import StateVector
from ..validation import check_choice, check_real
from .base import ControllerFault, StatefulController, action_limits, single_loop

ANTI_WINDUP = ("back-calculation", "conditional", "none")


class PID(StatefulController):
    """Discrete parallel-form PID with filtered derivative on the measurement.

    Parameters
    ----------
    kp, ki, kd : float
        Proportional, integral (per second) and derivative (seconds) gains, ``>= 0``; the sign
        of the loop is ``direction``.
    dt : float
        Sampling period ``h`` (the plant's ``dt``; 1 for a plant in ticks).
    tf : float, optional
        Time constant of the derivative filter, ``>= 0``.  Default ``kd / (kp N)`` with
        ``N = n_filter`` (``Td / N``, Astrom-Hagglund), or ``dt`` when ``kp = 0``.
    n_filter : float
        ``N`` of the default filter, ``> 0`` (typical 2 to 20).
    b, c : float
        Set-point weights of the proportional and derivative terms, in ``[0, 1]``.
    u_min, u_max : float
        Output limits (``-inf``/``inf`` for none); ``u_min <= u_max``.
    anti_windup : {"back-calculation", "conditional", "none"}
        Anti-windup scheme.
    tt : float, optional
        Tracking time constant of the back-calculation, ``> 0``.
    direction : {1, -1}
        ``-1`` for a reverse-acting loop (the plant's gain is negative).
    u0 : float
        Output bias (the operating point's action).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> pid = ic.PID(kp=0.5, ki=0.1, kd=0.0)
    >>> run = ic.simulate(ic.plants.make("linear-oscillator"), pid, 0.5, steps=3)
    >>> [round(float(u), 3) for u in run.u[:, 0]]
    [0.25, 0.287, 0.321]
    """

    n_y = 1
    n_r = 1
    n_u = 1
    preview = 0
    checkpoint_seed = False  # deterministic: the seed is not part of a checkpoint's fingerprint
    signal_units = {"p": None, "i": None, "d": None, "v": "u"}

    def __init__(self, kp: float = 1.0, ki: float = 0.0, kd: float = 0.0, *, dt: float = 1.0,
                 tf: float | None = None, n_filter: float = 10.0, b: float = 1.0, c: float = 0.0,
                 u_min: float = -math.inf, u_max: float = math.inf,
                 anti_windup: str = "back-calculation", tt: float | None = None,
                 direction: int = 1, u0: float = 0.0, seed=None):
        self.kp = check_real("kp", kp, low=0.0)
        self.ki = check_real("ki", ki, low=0.0)
        self.kd = check_real("kd", kd, low=0.0)
        self.dt = check_real("dt", dt, low=0.0, low_open=True)
        self.n_filter = check_real("n_filter", n_filter, low=0.0, low_open=True)
        if tf is None:
            tf = self.kd / (self.kp * self.n_filter) if self.kp > 0 else self.dt
        self.tf = check_real("tf", tf, low=0.0)
        self.b = check_real("b", b, low=0.0, high=1.0)
        self.c = check_real("c", c, low=0.0, high=1.0)
        self.u_min, self.u_max = action_limits(u_min, u_max)
        self.anti_windup = check_choice("anti_windup", anti_windup, ANTI_WINDUP)
        if tt is None:
            ti = self.kp / self.ki if self.ki > 0 and self.kp > 0 else self.dt
            td = self.kd / self.kp if self.kp > 0 else 0.0
            tt = math.sqrt(ti * td) if td > 0 else ti
            tt = max(tt, self.dt)
        self.tt = check_real("tt", tt, low=0.0, low_open=True)
        if isinstance(direction, bool | str) or direction not in (1, -1):
            raise ValueError(f"direction={direction!r} is not allowed: choose 1 or -1")
        self.direction = int(direction)
        self.u0 = check_real("u0", u0)
        self.seed = seed  # unused: the PID is deterministic; accepted for the registry
        self._ad = self.tf / (self.tf + self.dt)
        self._bd = self.kd / (self.tf + self.dt)
        # The order of the layout is the one step() reads and writes the flat vector in.
        self.state = StateVector({"I": (), "D": (), "yd_prev": (), "started": (), "u": ()})
        self.reset()

    @property
    def params(self) -> dict[str, float | str | int]:
        """The constructor's parameters (to record beside results)."""
        return {"kp": self.kp, "ki": self.ki, "kd": self.kd, "dt": self.dt, "tf": self.tf,
                "b": self.b, "c": self.c, "u_min": self.u_min, "u_max": self.u_max,
                "anti_windup": self.anti_windup, "tt": self.tt, "direction": self.direction,
                "u0": self.u0}

    def reset(self) -> None:
        """Integral, filter and derivative memory back to zero."""
        self.state.flat[...] = 0.0
        self._last: tuple[float, ...] | None = None
        self._signals: dict[str, np.ndarray] = {}

    def _terms(self, y: float, r: float, i: float, d_prev: float, yd_prev: float,
               started: float):
        """``p``, ``d``, ``v``, ``u`` and ``yd`` of the tick from the state's scalars."""
        yd = self.c * r - y
        yd_prev = yd_prev if started else yd  # no kick at the first tick
        p = self.kp * (self.b * r - y)
        d = self._ad * d_prev + self._bd * (yd - yd_prev)
        v = self.u0 + self.direction * (p + i + d)
        u = min(max(v, self.u_min), self.u_max)
        return p, d, v, u, yd

    def output(self, y, r) -> np.ndarray:
        """The action :meth:`step` would return for ``(y, r)``, without changing the state."""
        y, r = single_loop("PID", y, r)
        return np.array([self._terms(y, r, *self.state.flat.tolist()[:4])[3]])

    def step(self, y, r) -> np.ndarray:
        """One tick: ``u[k]`` from ``y[k]`` and ``r[k]``; then the integral is updated."""
        y, r = single_loop("PID", y, r)
        if not (math.isfinite(y) and math.isfinite(r)):
            raise ControllerFault(f"PID got a non-finite input y={y}, r={r}")
        flat = self.state.flat
        i_old, d_prev, yd_prev, started, _ = flat.tolist()  # the layout's order
        p, d, v, u, yd = self._terms(y, r, i_old, d_prev, yd_prev, started)
        e = r - y
        if self.anti_windup == "back-calculation":
            i_new = i_old + self.ki * self.dt * e + self.dt / self.tt * self.direction * (u - v)
        elif self.anti_windup == "conditional":
            pushing = (v > self.u_max and self.direction * e > 0) or (
                v < self.u_min and self.direction * e < 0)
            i_new = i_old if pushing else i_old + self.ki * self.dt * e
        else:
            i_new = i_old + self.ki * self.dt * e
        flat[:] = (i_new, d, yd, 1.0, u)  # I, D, yd_prev, started, u
        self._last = (p, i_old, d, v, u)
        self._signals = {}
        return np.array([u])

    def signals(self) -> dict[str, np.ndarray]:
        """The last tick's terms ``p``, ``i``, ``d`` (PID units), unsaturated output ``v`` and
        ``saturated`` (1 when the output limit was active)."""
        if self._last is not None and not self._signals:  # made when asked for, once a tick
            p, i_old, d, v, u = self._last
            self._signals = {"p": np.array([p]), "i": np.array([i_old]), "d": np.array([d]),
                             "v": np.array([v]), "saturated": np.array([float(u != v)])}
        return self._signals

    def frozen(self) -> PID:
        """The PID does not learn: a copy with the same parameters and state."""
        twin = PID(**{k: v for k, v in self.params.items()})
        twin.set_state(self.get_state())
        return twin

    def transfer_function(self):
        """``C(z)`` from ``e`` to ``u - u0`` for ``b = c = 1`` and no limits (python-control).

        Examples
        --------
        >>> C = PID(kp=1.0, ki=0.5, kd=0.2, tf=0.1).transfer_function()
        >>> C.dt
        1.0
        """
        from ..iosys import pid_transfer_function

        return pid_transfer_function(self.kp, self.ki, self.kd, self.tf, self.dt,
                                     self.direction)

    def __repr__(self) -> str:
        return (f"PID(kp={self.kp:.4g}, ki={self.ki:.4g}, kd={self.kd:.4g}, "
                f"direction={self.direction}, anti_windup={self.anti_windup!r})")
