"""Model-free adaptive control, compact-form dynamic linearisation (Hou and Jin, *Model Free
Adaptive Control*, CRC 2013, chapter 4; Hou and Jin, IEEE TNN 22(12), 2011).

The plant is taken as ``Delta y[k+1] = phi[k] Delta u[k]`` near every operating point, with
``phi[k]`` its pseudo-partial derivative (PPD), estimated and used at each tick::

    phi[k] = phi[k-1] + eta Delta u[k-1] (Delta y[k] - phi[k-1] Delta u[k-1])
                        / (mu + Delta u[k-1]^2)
    phi[k] = phi0   if |phi[k]| <= eps, or |Delta u[k-1]| <= eps, or sign(phi[k]) != sign(phi0)
    u[k]   = u[k-1] + rho phi[k] (y*[k+1] - y[k]) / (lambda + phi[k]^2)

``y*[k+1]`` is the set point of the next tick, so the controller is shown the reference one
tick ahead (``preview = 1``); the action is clipped to ``[u_min, u_max]`` and the clipped value
is the ``u[k-1]`` of the next tick.  The controller works in the signals ``simulate`` gives it
(the plant's normalised units).
"""

from __future__ import annotations

import math

import numpy as np

from ..protocols import normalised_limits
from ..state import StateVector
from ..validation import check_plant, check_real
from .base import ControllerFault, StatefulController, action_limits, single_loop


class MFAC(StatefulController):
    """Compact-form dynamic-linearisation model-free adaptive controller (Hou).

    Parameters
    ----------
    eta : float
        Step of the PPD estimate, in ``(0, 2)``; default 0.5.
    mu : float
        Weight of the PPD's change, ``> 0``; default 1.
    rho : float
        Step of the control law, in ``(0, 1]``; default 0.6.
    lam : float
        Weight ``lambda`` of the action's change, ``> 0``; default 200 (a slow integral
        action: with a plant sampled fast against its time constant, a small ``lambda`` makes
        the loop oscillate).
    phi0 : float
        Initial PPD and its reset value, non-zero (its sign is the plant's); default 0.5.
    eps : float
        Reset threshold ``eps``, ``>= 0``; default 1e-5.
    u0 : float
        Action before the first tick; default 0.
    u_min, u_max : float
        Action limits; default none.
    seed : ignored
        Accepted for the registry (the MFAC is deterministic).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("first-order-lag")
    >>> run = ic.simulate(plant, MFAC.for_plant(plant), 0.5, steps=1000)
    >>> round(float(run.y[-1, 0]), 2)
    0.5
    """

    n_y = 1
    n_r = 1
    n_u = 1
    preview = 1
    learn = True  # False in a frozen copy: the PPD estimate is held
    signal_units = {"phi": None}

    def __init__(self, eta: float = 0.5, mu: float = 1.0, rho: float = 0.6, lam: float = 200.0,
                 *, phi0: float = 0.5, eps: float = 1e-5, u0: float = 0.0,
                 u_min: float = -math.inf, u_max: float = math.inf, seed=None):
        self.eta = check_real("eta", eta, low=0.0, high=2.0, low_open=True, high_open=True)
        self.mu = check_real("mu", mu, low=0.0, low_open=True)
        self.rho = check_real("rho", rho, low=0.0, high=1.0, low_open=True)
        self.lam = check_real("lam", lam, low=0.0, low_open=True)
        self.phi0 = check_real("phi0", phi0)
        if self.phi0 == 0:
            raise ValueError("phi0=0 is not allowed: its sign is the plant's direction")
        self.eps = check_real("eps", eps, low=0.0)
        self.u_min, self.u_max = action_limits(u_min, u_max)
        self.u0 = check_real("u0", u0)
        self.seed = seed
        self.state = StateVector({"phi": (), "u_prev": (), "du_prev": (), "y_prev": (),
                                  "started": ()})
        self._signals: dict[str, np.ndarray] = {}
        self.reset()

    @classmethod
    def for_plant(cls, plant, **params) -> MFAC:
        """An MFAC with the plant's action limits (normalised units); ``u0`` their middle where
        both are finite."""
        check_plant("plant", plant)
        lo, hi = normalised_limits(plant)
        params.setdefault("u_min", float(lo[0]))
        params.setdefault("u_max", float(hi[0]))
        if math.isfinite(params["u_min"]) and math.isfinite(params["u_max"]):
            params.setdefault("u0", (params["u_min"] + params["u_max"]) / 2.0)
        return cls(**params)

    @property
    def params(self) -> dict:
        """The constructor's parameters (to record beside results)."""
        return {"eta": self.eta, "mu": self.mu, "rho": self.rho, "lam": self.lam,
                "phi0": self.phi0, "eps": self.eps, "u0": self.u0, "u_min": self.u_min,
                "u_max": self.u_max}

    def reset(self) -> None:
        """PPD back to ``phi0``, the past action to ``u0``, no past measurement."""
        self.state.flat[...] = 0.0
        self.state.set("phi", self.phi0)
        self.state.set("u_prev", self.u0)
        self._signals = {}

    def _estimate(self, y: float, learn: bool = True) -> float:
        """``phi[k]`` from ``y[k]`` (the PPD update and its reset)."""
        s = self.state
        phi = s.get("phi")
        if not s.get("started") or not learn:
            return phi
        du = s.get("du_prev")
        dy = y - s.get("y_prev")
        phi = phi + self.eta * du * (dy - phi * du) / (self.mu + du * du)
        if abs(phi) <= self.eps or abs(du) <= self.eps or np.sign(phi) != np.sign(self.phi0):
            phi = self.phi0
        return phi

    def _action(self, phi: float, y: float, r: float) -> float:
        u = self.state.get("u_prev") + self.rho * phi * (r - y) / (self.lam + phi * phi)
        return min(max(u, self.u_min), self.u_max)

    def output(self, y, r) -> np.ndarray:
        """The action :meth:`step` would return for ``(y, r)``, without changing the state."""
        y, r = single_loop("MFAC", y, r)
        return np.array([self._action(self._estimate(y, self.learn), y, r)])

    def step(self, y, r) -> np.ndarray:
        """One tick: the PPD estimate from ``y[k]``, then ``u[k]`` toward ``r = y*[k+1]``."""
        y, r = single_loop("MFAC", y, r)
        if not (math.isfinite(y) and math.isfinite(r)):
            raise ControllerFault(f"MFAC got a non-finite input y={y}, r={r}")
        s = self.state
        phi = self._estimate(y, self.learn)
        u = self._action(phi, y, r)
        if not math.isfinite(u):
            raise ControllerFault(f"MFAC action is not finite: phi={phi}")
        s.set("phi", phi)
        s.set("du_prev", u - s.get("u_prev"))
        s.set("u_prev", u)
        s.set("y_prev", y)
        s.set("started", 1.0)
        self._signals = {"phi": np.array([phi])}
        return np.array([u])

    def signals(self) -> dict[str, np.ndarray]:
        """The last tick's PPD estimate ``phi``."""
        return self._signals

    def frozen(self) -> MFAC:
        """A copy whose PPD estimate stays where it is (the control law still integrates)."""
        twin = MFAC(**self.params)
        twin.learn = False
        twin.set_state(self.state.flat.copy())  # another configuration (learn off): the raw vector
        return twin

    def __repr__(self) -> str:
        return f"MFAC(eta={self.eta:g}, mu={self.mu:g}, rho={self.rho:g}, lam={self.lam:g})"


__all__ = ["MFAC"]
