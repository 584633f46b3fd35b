"""The dead time of a model (structurally in CasADi, or by simulation) and EPSAC's prediction
by simulation: the base and step responses of any model with numpy
``update``/``output`` functions (a user's nonlinear python-control plant, an identified model),
for :class:`~ideomotor_ctrl.controllers.nmpc.NEPSAC` where the model has no CasADi form.

The original EPSAC scheme (De Keyser 2003, as docs/plants.rst section 5 reads it): the base
response ``Y_base`` is the model's output under the base moves ``U_base``; the step responses
are the output changes when one free move is changed.  Here each column ``G[:, i]`` is the
central difference ``(Y(U + h e_i) - Y(U - h e_i)) / 2h`` with ``h = 1e-6`` of the action's
scale; where ``U_i + h`` or ``U_i - h`` leaves the limits (whose clipping is a kink), the
one-sided second-order difference inward (``(-3 Y(U) + 4 Y(U +- h e_i) - Y(U +- 2h e_i)) /
(+-2h)``) takes its place.  Both are exact to round-off on a linear model and to ``O(h^2)``
on a smooth one.

A time-varying model (``time_varying``) is called with ``t = (k + j) dt`` at prediction step
``j`` of tick ``k``, as ``simulate`` calls the plant.

Examples
--------
>>> import ideomotor_ctrl as ic
>>> plant = ic.plants.make("linear-oscillator")
>>> simulated_dead_time(plant)
1
"""

from __future__ import annotations

import numpy as np

from ..plants.casadi_form import casadi_functions

FD_STEP = 1e-6
"""Finite-difference step of the step responses, as a fraction of the action's scale."""


def _tick(model) -> float:
    dt = getattr(model, "dt", True)
    return 1.0 if dt is True or dt is None else float(dt)


def model_time(model, ticks: float) -> float:
    """The time ``ticks * dt`` of a model (``dt = True``: ticks).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> model_time(ic.plants.make("heating-tank"), 3)
    6.0
    """
    return float(ticks) * _tick(model)


def _caller(model):
    """``update(x, u, t)`` and ``output(x, t)`` of ``model``, the time given only where the
    model reads it."""
    if getattr(model, "time_varying", False):
        return (lambda x, u, t: model.update(x, u, t=t)), (lambda x, t: model.output(x, t=t))
    return (lambda x, u, t: model.update(x, u)), (lambda x, t: model.output(x))


def dead_time(model, horizon: int = 400) -> int:
    """First ``j >= 1`` such that ``y[k + j]`` depends on ``u[k]`` (structurally, in CasADi).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> dead_time(ic.plants.make("rnn-delayed", seed=0))
    51
    """
    import casadi as ca

    F, H = casadi_functions(model)
    x = ca.SX.sym("x", model.n_x)
    u = ca.SX.sym("u", model.n_u)
    zero = ca.DM.zeros(model.n_u)
    xj = F(x, u)
    for j in range(1, horizon + 1):
        if ca.jacobian(H(xj), u).nnz() > 0:
            return j
        xj = F(xj, zero)
    raise ValueError(f"model {model.name!r}: the output does not depend on the input within "
                     f"{horizon} ticks")


def simulated_dead_time(model, horizon: int = 400, t0: float = 0.0) -> int:
    """First ``j >= 1`` such that ``y[k + j]`` moves when ``u[k]`` does, found by simulation:
    the smallest over three starts (``model.x0``, and the states after 20 ticks of the action
    at its scaling's offset plus and minus half its scale, clipped to the limits), each with
    the action at the offset and with it moved by a tenth of its scale for one tick.  (From an
    equilibrium an input may show later than it can: the heating tank's flow, with the tank
    at its inlet temperature.)

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> simulated_dead_time(ic.plants.make("rnn-delayed", seed=0))
    51
    """
    update, output = _caller(model)
    n_u, sc, dt = model.n_u, model.scaling, _tick(model)
    lo, hi = np.asarray(model.u_min, float), np.asarray(model.u_max, float)
    offset = np.broadcast_to(np.asarray(sc.u_offset, float), (n_u,))
    scale = np.abs(np.broadcast_to(np.asarray(sc.u_scale, float), (n_u,)))
    mid = np.clip(offset, lo, hi)
    moved = np.where(mid + 0.1 * scale <= hi, mid + 0.1 * scale, mid - 0.1 * scale)
    starts = [np.array(model.x0, dtype=float)]
    for sign in (1.0, -1.0):
        x = starts[0].copy()
        for j in range(20):
            x = np.asarray(update(x, np.clip(offset + sign * 0.5 * scale, lo, hi),
                                  t0 + j * dt), float)
        starts.append(x)
    best = None
    for start in starts:
        xa, xb = start.copy(), start.copy()
        t_start = t0 + (0 if start is starts[0] else 20 * dt)
        for j in range(1, (best or horizon + 1)):
            t = t_start + (j - 1) * dt
            xa = np.asarray(update(xa, mid, t), float)
            xb = np.asarray(update(xb, moved if j == 1 else mid, t), float)
            ya, yb = np.asarray(output(xa, t + dt), float), np.asarray(output(xb, t + dt), float)
            if np.any(np.abs(ya - yb) > 1e-12 * (1.0 + np.abs(ya))):
                best = j
                break
    if best is None:
        raise ValueError(f"model {getattr(model, 'name', model)!r}: the output does not move "
                         f"with the input within {horizon} ticks")
    return best


class SimulatedPrediction:
    """``(Y_base, G)`` of NEPSAC's horizon by simulating ``model`` (module docstring).

    Parameters
    ----------
    model : Plant-like
        ``update``, ``output``, ``n_u``, ``scaling`` (the action scale sets ``h``).
    N1, N2, Nu : int
        Criterion window and free moves (as NEPSAC's).
    lo, hi : ndarray
        The action limits the moves respect (physical).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("linear-oscillator")
    >>> pred = SimulatedPrediction(plant, 1, 5, 2, np.array([-np.inf]), np.array([np.inf]))
    >>> Y, G = pred(plant.x0, np.zeros(2))
    >>> Y.shape, G.shape
    ((5,), (5, 2))
    """

    def __init__(self, model, N1: int, N2: int, Nu: int, lo, hi):
        self.model, self.N1, self.N2, self.Nu = model, N1, N2, Nu
        self.n_u = model.n_u
        self._update, self._output = _caller(model)
        self._dt = _tick(model)
        self._h = FD_STEP * np.abs(np.broadcast_to(model.scaling.u_scale, (self.n_u,)))
        self._lo, self._hi = np.tile(lo, Nu), np.tile(hi, Nu)

    def rollout(self, x, U, t0: float = 0.0) -> np.ndarray:
        """Outputs ``N1 .. N2`` (stacked) from state ``x`` under the free moves ``U``."""
        nu = self.n_u
        x = np.array(x, dtype=float)
        ys = []
        for j in range(self.N2):
            i = min(j, self.Nu - 1)
            t = t0 + j * self._dt
            x = np.asarray(self._update(x, U[i * nu:(i + 1) * nu], t), dtype=float)
            if j + 1 >= self.N1:
                ys.append(np.asarray(self._output(x, t + self._dt), dtype=float).ravel())
        return np.concatenate(ys)

    def __call__(self, x, U, t0: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        U = np.asarray(U, dtype=float)
        Y = self.rollout(x, U, t0)
        G = np.empty((Y.size, U.size))
        h_all = np.tile(self._h, self.Nu)
        for i in range(U.size):
            h = h_all[i]
            e = np.zeros(U.size)
            e[i] = h
            up_ok, down_ok = U[i] + h <= self._hi[i], U[i] - h >= self._lo[i]
            if up_ok and down_ok:
                G[:, i] = (self.rollout(x, U + e, t0) - self.rollout(x, U - e, t0)) / (2 * h)
            else:
                s = 1.0 if up_ok or not down_ok else -1.0
                y1 = self.rollout(x, U + s * e, t0)
                y2 = self.rollout(x, U + 2 * s * e, t0)
                G[:, i] = (-3 * Y + 4 * y1 - y2) / (2 * s * h)
        return Y, G


class SimulatedStep:
    """One NEPSAC linearisation and QP with :class:`SimulatedPrediction`: the criterion and
    bounds of ``ctrl`` (a :class:`~ideomotor_ctrl.controllers.nmpc.NEPSAC`) in numpy, solved
    by its ``qp`` (a ``casadi.conic`` with the move matrix ``D``'s sparsity).

    Calling it with ``(x, U, target, u_prev, t0)`` gives ``(Y_base, G, dU, ok)`` as
    ``NEPSAC._call`` does.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> from ideomotor_ctrl.controllers.nmpc import NEPSAC
    >>> ctrl = NEPSAC(ic.plants.make("linear-oscillator"), N2=10, prediction="simulation")
    >>> isinstance(ctrl._sim, SimulatedStep)
    True
    """

    def __init__(self, model, ctrl, qp, D):
        self.qp, self.D, self.n_u = qp, D, ctrl.n_u
        self.predict = SimulatedPrediction(model, ctrl.N1, ctrl.N2, ctrl.Nu, ctrl._lo, ctrl._hi)
        self.wy = np.tile(1.0 / ctrl._ys**2, ctrl.N2 - ctrl.N1 + 1)
        self.DtWu = D.T * (ctrl.lam * np.tile(1.0 / ctrl._us**2, ctrl.Nu))
        self.lo, self.hi = np.tile(ctrl._lo, ctrl.Nu), np.tile(ctrl._hi, ctrl.Nu)
        self.dmax = np.tile(ctrl.du_max, ctrl.Nu)
        self.eye = np.eye(D.shape[0])

    def __call__(self, x, U, target, u_prev, t0: float = 0.0):
        Y, G = self.predict(x, U, t0)
        if not (np.isfinite(Y).all() and np.isfinite(G).all()):
            return None, None, None, False
        mv = self.D @ U
        mv[: self.n_u] -= u_prev
        Gw = G.T * self.wy
        H = 2.0 * (Gw @ G + self.DtWu @ self.D)
        H = H + 1e-10 * max(float(np.max(np.diag(H))), 1e-300) * self.eye
        g = 2.0 * (-Gw @ (target - Y) + self.DtWu @ mv)
        try:
            sol = self.qp(h=H, g=g, a=self.D, lbx=self.lo - U, ubx=self.hi - U,
                          lba=-self.dmax - mv, uba=self.dmax - mv)
        except RuntimeError:
            return None, None, None, False
        dU = np.asarray(sol["x"]).ravel()
        ok = bool(self.qp.stats().get("success", True)) and bool(np.isfinite(dU).all())
        return Y, G, dU, ok


__all__ = ["FD_STEP", "SimulatedPrediction", "SimulatedStep", "dead_time", "model_time",
           "simulated_dead_time"]
