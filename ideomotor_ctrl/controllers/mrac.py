"""Model-reference adaptive control of a first-order plant (Astrom and Wittenmark, *Adaptive
Control*, 2nd ed. 1995, sections 5.2 and 5.3), sampled per tick.

Plant ``dy/dt = -a y + b u`` (``b`` of known sign ``direction``), reference model
``dy_m/dt = -a_m y_m + b_m u_c`` with ``a_m = 1 / T_m`` and ``b_m = g / T_m`` (``T_m`` the
model's time constant in s, ``g`` its static gain).  The control law and the adaptation::

    u   = theta_1 u_c - theta_2 y,        e = y - y_m
    MIT rule:       dtheta_1/dt = -gamma s (a_m / (p + a_m) u_c) e,
                    dtheta_2/dt =  gamma s (a_m / (p + a_m) y) e
    Lyapunov rule:  dtheta_1/dt = -gamma s u_c e,   dtheta_2/dt = gamma s y e

(``s = direction``).  The matching values, where ``y`` follows ``y_m`` exactly, are
``theta_1 = b_m / b`` and ``theta_2 = (a_m - a) / b``; for the plant sampled with a
zero-order hold, ``y[k+1] = p y[k] + q u[k]``, and the model sampled likewise,
``y_m[k+1] = phi y_m[k] + (1 - phi) g u_c[k]``, they are ``theta_1 = (1 - phi) g / q`` and
``theta_2 = (p - phi) / q`` (:func:`matching_parameters`).

Sampling (ours): at tick ``k`` the parameters take one Euler step of ``dt`` with the error
``e[k]`` and the regressors of tick ``k - 1`` (for the MIT rule, their filtered values,
filter ``a_m / (p + a_m)`` sampled exactly), the signals ``u[k - 1]`` was computed from; then
``u[k]`` is computed and clipped to ``[u_min, u_max]``.

The command ``u_c``: with ``reference = "command"`` (default) the reference ``r`` is the
command and the controller runs the model itself; with ``reference = "model-output"`` the
reference is the model's own output (the task "follow the reference model's response"), shown
one tick ahead (``preview = 1``), and the command is recovered from it,
``u_c[k] = (r[k+1] - phi r[k]) / ((1 - phi) g)``.

The controller works in the signals ``simulate`` gives it (the plant's normalised units).
"""

from __future__ import annotations

import math

import numpy as np

from ..protocols import normalised_limits
from ..state import StateVector
from ..validation import check_choice, check_plant, check_real
from .base import ControllerFault, StatefulController, action_limits, single_loop

RULES = ("mit", "lyapunov")
REFERENCES = ("command", "model-output")


def matching_parameters(pole: float, gain: float, *, model_time_constant: float,
                        model_gain: float = 1.0, dt: float = 1.0) -> tuple[float, float]:
    """``(theta_1, theta_2)`` at which the sampled plant ``y[k+1] = pole y[k] + gain u[k]``
    follows the sampled reference model exactly (module docstring).

    Examples
    --------
    >>> matching_parameters(0.5, 1.0, model_time_constant=1.0, dt=math.log(2.0))
    (0.5, 0.0)
    """
    phi = math.exp(-dt / model_time_constant)
    return (1.0 - phi) * model_gain / gain, (pole - phi) / gain


class MRAC(StatefulController):
    """Model-reference adaptive controller of a first-order plant (MIT or Lyapunov rule).

    Parameters
    ----------
    rule : {"mit", "lyapunov"}
        Adaptation rule; default ``"mit"``.
    gamma : float
        Adaptation gain ``gamma``, ``>= 0`` (0: no adaptation); default 0.5.
    model_time_constant : float
        ``T_m`` of the reference model in s, ``> 0``; default 1.
    model_gain : float
        Static gain ``g`` of the reference model, non-zero; default 1.
    dt : float
        Sampling period in s, ``> 0``; default 1 (:meth:`for_plant`: the plant's).
    reference : {"command", "model-output"}
        What the reference is (module docstring); default ``"command"``.
    theta0 : tuple of float
        Initial ``(theta_1, theta_2)``; default ``(0, 0)``.
    direction : {1, -1}
        Sign of the plant's gain ``b``; default 1.
    u_min, u_max : float
        Action limits; default none.
    seed : ignored
        Accepted for the registry (the MRAC is deterministic).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> ctrl = MRAC.for_plant(ic.plants.make("first-order-lag"), gamma=2.0)
    >>> run = ic.simulate(ic.plants.make("first-order-lag"), ctrl,
    ...                   ic.targets.square_wave(period=400), steps=200)
    >>> run.status, ctrl.theta[0] > 0
    ('finished', True)
    """

    n_y = 1
    n_r = 1
    n_u = 1
    signal_units = {"y_m": "y", "theta_1": None, "theta_2": None}

    def __init__(self, rule: str = "mit", gamma: float = 0.5, *,
                 model_time_constant: float = 1.0, model_gain: float = 1.0, dt: float = 1.0,
                 reference: str = "command", theta0=(0.0, 0.0), direction: int = 1,
                 u_min: float = -math.inf, u_max: float = math.inf, seed=None):
        self.rule = check_choice("rule", rule, RULES)
        self.gamma = check_real("gamma", gamma, low=0.0)
        self.model_time_constant = check_real("model_time_constant", model_time_constant,
                                              low=0.0, low_open=True)
        self.model_gain = check_real("model_gain", model_gain)
        if self.model_gain == 0:
            raise ValueError("model_gain=0 is not allowed: the model must follow its command")
        self.dt = check_real("dt", dt, low=0.0, low_open=True)
        self.reference = check_choice("reference", reference, REFERENCES)
        theta0 = np.asarray(theta0, dtype=float).reshape(-1)
        if theta0.shape != (2,) or not np.all(np.isfinite(theta0)):
            raise ValueError(f"theta0={theta0.tolist()} must be two finite numbers")
        self.theta0 = (float(theta0[0]), float(theta0[1]))
        if direction not in (1, -1):
            raise ValueError(f"direction={direction!r} is not allowed: choose 1 or -1")
        self.direction = int(direction)
        self.u_min, self.u_max = action_limits(u_min, u_max)
        self.seed = seed
        self.preview = 1 if self.reference == "model-output" else 0
        self._phi = math.exp(-self.dt / self.model_time_constant)
        self.state = StateVector({"theta": (2,), "y_m": (), "filtered": (2,), "past": (2,),
                                  "r_prev": (), "started": (), "u": ()})
        self._signals: dict[str, np.ndarray] = {}
        self.reset()

    @classmethod
    def for_plant(cls, plant, **params) -> MRAC:
        """An MRAC with the plant's sampling time and action limits (normalised units)."""
        check_plant("plant", plant)
        lo, hi = normalised_limits(plant)
        params.setdefault("u_min", float(lo[0]))
        params.setdefault("u_max", float(hi[0]))
        params.setdefault("dt", 1.0 if plant.dt is True else float(plant.dt))
        return cls(**params)

    @property
    def params(self) -> dict:
        """The constructor's parameters (to record beside results)."""
        return {"rule": self.rule, "gamma": self.gamma,
                "model_time_constant": self.model_time_constant, "model_gain": self.model_gain,
                "dt": self.dt, "reference": self.reference, "theta0": list(self.theta0),
                "direction": self.direction, "u_min": self.u_min, "u_max": self.u_max}

    @property
    def theta(self) -> tuple[float, float]:
        """The current ``(theta_1, theta_2)``."""
        return float(self.state.theta[0]), float(self.state.theta[1])

    def reset(self) -> None:
        """Parameters back to ``theta0``, the model and the filters at rest."""
        self.state.flat[...] = 0.0
        self.state.theta[:] = self.theta0
        self._signals = {}

    def _command_and_model(self, r: float) -> tuple[float, float]:
        """``(u_c[k], y_m[k])`` for the reference ``r`` shown at this tick."""
        s = self.state
        if self.reference == "command":
            return r, s.get("y_m")
        if not s.get("started"):
            return r / self.model_gain, r  # no past: the model taken at rest at r
        ym = s.get("r_prev")
        return (r - self._phi * ym) / ((1.0 - self._phi) * self.model_gain), ym

    def _adapted(self, y: float, ym: float) -> np.ndarray:
        """The parameters after this tick's adaptation step (``e[k]``, the past regressors)."""
        s = self.state
        theta = s.theta.copy()
        if not s.get("started") or self.gamma == 0:
            return theta
        e = y - ym
        reg = s.filtered if self.rule == "mit" else s.past
        rate = self.gamma * self.direction * self.dt * e
        theta[0] -= rate * reg[0]
        theta[1] += rate * reg[1]
        return theta

    def _action(self, theta, uc: float, y: float) -> tuple[float, float]:
        v = theta[0] * uc - theta[1] * y
        return v, min(max(v, self.u_min), self.u_max)

    def output(self, y, r) -> np.ndarray:
        """The action :meth:`step` would return for ``(y, r)``, without changing the state."""
        y, r = single_loop("MRAC", y, r)
        uc, ym = self._command_and_model(r)
        return np.array([self._action(self._adapted(y, ym), uc, y)[1]])

    def step(self, y, r) -> np.ndarray:
        """One tick: adapt the parameters with ``e[k]``, then ``u[k]`` from ``y[k]``, ``r``."""
        y, r = single_loop("MRAC", y, r)
        if not (math.isfinite(y) and math.isfinite(r)):
            raise ControllerFault(f"MRAC got a non-finite input y={y}, r={r}")
        s = self.state
        uc, ym = self._command_and_model(r)
        theta = self._adapted(y, ym)
        if not np.all(np.isfinite(theta)):
            raise ControllerFault(f"MRAC parameters left the finite numbers: {theta.tolist()}")
        v, u = self._action(theta, uc, y)
        phi = self._phi
        s.theta[:] = theta
        s.filtered[0] = phi * s.filtered[0] + (1.0 - phi) * uc
        s.filtered[1] = phi * s.filtered[1] + (1.0 - phi) * y
        s.past[:] = (uc, y)
        s.set("y_m", phi * ym + (1.0 - phi) * self.model_gain * uc)
        s.set("r_prev", r)
        s.set("started", 1.0)
        s.set("u", u)
        self._signals = {"y_m": np.array([ym]), "theta_1": theta[:1].copy(),
                         "theta_2": theta[1:].copy(), "saturated": np.array([float(u != v)])}
        return np.array([u])

    def signals(self) -> dict[str, np.ndarray]:
        """The last tick's model output ``y_m``, parameters ``theta_1``, ``theta_2`` and
        ``saturated`` (1 when the action limit was active)."""
        return self._signals

    def frozen(self) -> MRAC:
        """A copy that no longer adapts (``gamma = 0``), with the current state."""
        twin = MRAC(**(self.params | {"gamma": 0.0}))
        twin.set_state(self.state.flat.copy())  # another configuration (gamma 0): the raw vector
        return twin

    def __repr__(self) -> str:
        return (f"MRAC(rule={self.rule!r}, gamma={self.gamma:g}, "
                f"model_time_constant={self.model_time_constant:g})")


__all__ = ["MRAC", "REFERENCES", "RULES", "matching_parameters"]
