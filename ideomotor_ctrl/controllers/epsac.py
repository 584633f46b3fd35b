"""The dead time of a model (structurally in CasADi, or by simulation) and one iteration of
:class:`~ideomotor_ctrl.controllers.nmpc.NEPSAC`: the prediction and its QP, on the model's
CasADi form (:class:`CasadiStep`) or by simulation (:class:`SimulatedStep`: the base and step
responses of any model with numpy ``update``/``output`` functions, a user's nonlinear
python-control plant, where the model has no CasADi form).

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

On the CasADi form each piece is a CasADi Function built once and evaluated in place on numpy
buffers (:class:`~ideomotor_ctrl.plants.casadi_form.Evaluator`); the QP's Hessian, a function
of ``G`` alone, is evaluated again only when ``G`` changes (on a linear model without active
clipping, never after the first tick).

Examples
--------
>>> import ideomotor_ctrl as ic
>>> plant = ic.plants.make("linear-oscillator")
>>> simulated_dead_time(plant)
1
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..plants.casadi_form import Evaluator, casadi_functions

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


def rated_moves(du_max, Nu: int, qp_solver: str) -> np.ndarray:
    """Indices of the moves whose rate constraint ``|u[k+i] - u[k+i-1]| <= du_max`` the QP
    holds: all ``Nu * n_u``, or with ``daqp`` those of a finite ``du_max`` (a row whose bounds
    are both infinite can never bind, and daqp's dual active-set iterations never read it: the
    solution is the same bit for bit, measured; the other solvers' numbers would change).

    Examples
    --------
    >>> rated_moves(np.array([np.inf, 0.1]), 2, "daqp").tolist()
    [1, 3]
    >>> rated_moves(np.array([np.inf]), 2, "qrqp").tolist()
    [0, 1]
    """
    rated = np.tile(np.isfinite(np.asarray(du_max, dtype=float)), Nu)
    return np.flatnonzero(rated if qp_solver == "daqp" else np.ones_like(rated))


def move_qp(qp_solver: str, n_v: int, A) -> ca.Function:
    """NEPSAC's bounded QP in ``dU`` (``casadi.conic`` of ``qp_solver``, dense Hessian) with
    the constraint matrix ``A`` (the rows of the move matrix the QP holds, dense).

    Examples
    --------
    >>> move_qp("daqp", 2, np.eye(2)[:1]).name_in()[:3]
    ['h', 'g', 'a']
    """
    opts = {"error_on_fail": False}
    if qp_solver == "qrqp":
        opts |= {"print_iter": False, "print_header": False, "print_info": False}
    elif qp_solver == "osqp":
        opts |= {"osqp": {"verbose": False, "eps_abs": 1e-10, "eps_rel": 1e-10}}
    elif qp_solver == "qpoases":
        opts |= {"printLevel": "none"}
    A = np.asarray(A, dtype=float)
    a = ca.DM(A) if A.shape[0] else ca.DM(0, n_v)
    return ca.conic("nepsac_qp", qp_solver, {"h": ca.Sparsity.dense(n_v, n_v),
                                             "a": a.sparsity()}, opts)


class CasadiStep:
    """One NEPSAC linearisation and QP on a model's CasADi form: ``Y_base`` and ``G = dY/dU``
    from CasADi's derivatives of ``rollout`` (the stacked outputs ``N1 .. N2``), then the
    criterion and bounds of ``ctrl`` (a :class:`~ideomotor_ctrl.controllers.nmpc.NEPSAC`) and
    ``qp`` (:func:`move_qp`, constraints the rows ``rated`` of the move matrix ``D``).

    Four CasADi Functions built once, each reading the one before where it lies (numpy
    buffers, :class:`~ideomotor_ctrl.plants.casadi_form.Evaluator`): the prediction, the
    Hessian (with ``G' W_y``; evaluated again only when ``G`` changes bit for bit), the
    gradient and bounds, and the QP.  Calling it with ``(x, U, target, u_prev, t0)`` gives
    ``(Y_base, G, dU, ok)`` as ``NEPSAC._call`` does (``t0`` unused: the form is
    time-invariant).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> from ideomotor_ctrl.controllers.nmpc import NEPSAC
    >>> ctrl = NEPSAC(ic.plants.make("linear-oscillator"), N2=10)
    >>> Y, G, dU, ok = ctrl._step(np.zeros(2), np.zeros(3), np.ones(10), np.zeros(1))
    >>> Y.shape, G.shape, dU.shape, ok
    ((10,), (10, 3), (3,), True)
    """

    def __init__(self, rollout, ctrl, qp, D, rated):
        nu, nv, n_out = ctrl.n_u, D.shape[0], (ctrl.N2 - ctrl.N1 + 1) * ctrl.n_y
        x, U = ca.SX.sym("x", ctrl.n_x), ca.SX.sym("U", nv)
        Y = rollout(x, U)
        pred = ca.Function("nepsac_prediction", [x, U], [ca.densify(Y), ca.jacobian(Y, U)],
                           {"cse": True})
        sp = pred.sparsity_out(1)
        rows, cols = sp.get_triplet()
        self.G_index = np.asarray(rows, dtype=int) * nv + np.asarray(cols, dtype=int)
        self.n_v = nv
        wy = np.tile(1.0 / ctrl._ys**2, ctrl.N2 - ctrl.N1 + 1)
        wu = ctrl.lam * np.tile(1.0 / ctrl._us**2, ctrl.Nu)
        Dm = ca.DM(D)
        Um, Gm, Ym = ca.MX.sym("U", nv), ca.MX.sym("G", sp), ca.MX.sym("Y", n_out)
        target, u_prev = ca.MX.sym("target", n_out), ca.MX.sym("u_prev", nu)
        first = np.zeros((nv, nu))
        first[:nu] = np.eye(nu)
        # the move products over the nonzeros alone: the same sums in the same order (a
        # product 0 * v of a finite v adds nothing, and a sum started at +0 stays +0)
        mv = ca.mtimes(ca.sparsify(Dm), Um) - ca.mtimes(ca.sparsify(ca.DM(first)), u_prev)
        Gw = ca.mtimes(Gm.T, ca.diag(ca.DM(wy)))
        DtWu = ca.DM(D.T * wu)
        Hm = 2.0 * (ca.mtimes(Gw, Gm) + ca.DM(DtWu @ D))
        Hm = Hm + 1e-10 * ca.fmax(ca.mmax(ca.diag(Hm)), 1e-300) * ca.DM.eye(nv)
        hessian = ca.Function("nepsac_hessian", [Gm], [ca.densify(Hm), Gw])
        Gw = ca.MX.sym("Gw", Gw.sparsity())
        g = 2.0 * (-ca.mtimes(Gw, target - Ym) + ca.mtimes(ca.sparsify(DtWu), mv))
        lo, hi = np.tile(ctrl._lo, ctrl.Nu), np.tile(ctrl._hi, ctrl.Nu)
        dmax = np.tile(ctrl.du_max, ctrl.Nu)
        bounds = [(ca.DM(-dmax) - mv)[rated], (ca.DM(dmax) - mv)[rated], ca.DM(lo) - Um,
                  ca.DM(hi) - Um]
        gradient = ca.Function("nepsac_gradient", [Gw, Ym, Um, target, u_prev],
                               [ca.densify(e) for e in (g, *bounds)])
        a = np.asarray(ca.DM(D[rated]).nonzeros()) if len(rated) else np.zeros(0)
        self._functions = (pred, hessian, gradient, qp, a)
        self._wire()

    def _wire(self) -> None:
        """The buffers: each Function reads its inputs where the one before wrote them."""
        pred, hessian, gradient, qp, a = self._functions
        self.pred = Evaluator(pred)
        self.hessian = Evaluator(hessian)
        self.gradient = Evaluator(gradient, {0: self.hessian.res[1], 1: self.pred.res[0],
                                             2: self.pred.args[1]})
        H, (g, lba, uba, lbx, ubx) = self.hessian.res[0], self.gradient.res
        self.qp = Evaluator(qp, {0: H, 1: g, 2: np.array(a, dtype=float), 3: lba, 4: uba,
                                 5: lbx, 6: ubx})  # x0, lam_x0, lam_a0, q, p: zeros
        self._hessian_fresh = False

    def __getstate__(self) -> dict:
        return {"G_index": self.G_index, "n_v": self.n_v, "_functions": self._functions}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._wire()

    def __call__(self, x, U, target, u_prev, t0: float = 0.0):
        pred, hessian, gradient, qp = self.pred, self.hessian, self.gradient, self.qp
        pred.args[0][...] = x
        pred.args[1][...] = U
        Y, G_nz = pred.evaluate()
        G_last = hessian.args[0]
        if not (self._hessian_fresh and (G_last.view(np.int64) == G_nz.view(np.int64)).all()):
            G_last[...] = G_nz  # G changed (compared bit for bit): the Hessian again
            hessian.evaluate()
            self._hessian_fresh = hessian.status == 0
        gradient.args[3][...] = target
        gradient.args[4][...] = u_prev
        gradient.evaluate()
        try:
            dU = qp.evaluate()[0]
        except RuntimeError:  # an ill-posed QP (cannot happen with feasible bounds)
            return None, None, None, False
        if pred.status or hessian.status or gradient.status or qp.status:
            return None, None, None, False  # an evaluation failed (as the call raising)
        G = np.zeros((Y.size, self.n_v))
        G.ravel()[self.G_index] = G_nz
        ok = bool(qp.stats().get("success", True)) and bool(np.isfinite(dU).all())
        return Y.copy(), G, dU.copy(), ok


class SimulatedStep:
    """One NEPSAC linearisation and QP with :class:`SimulatedPrediction`: the criterion and
    bounds of ``ctrl`` (a :class:`~ideomotor_ctrl.controllers.nmpc.NEPSAC`) in numpy, solved
    by its ``qp`` (a ``casadi.conic`` whose constraints are the rows ``rated`` of the move
    matrix ``D``, all of them by default: ``NEPSAC._rated_moves``).

    Calling it with ``(x, U, target, u_prev, t0)`` gives ``(Y_base, G, dU, ok)`` as
    ``NEPSAC._call`` does.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> from ideomotor_ctrl.controllers.nmpc import NEPSAC
    >>> ctrl = NEPSAC(ic.plants.make("linear-oscillator"), N2=10, prediction="simulation")
    >>> isinstance(ctrl._step, SimulatedStep)
    True
    """

    def __init__(self, model, ctrl, qp, D, rated=None):
        self.qp, self.D, self.n_u = qp, D, ctrl.n_u
        self.rated = np.arange(D.shape[0]) if rated is None else np.asarray(rated, dtype=int)
        self.A = D[self.rated]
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
            rated = self.rated
            sol = self.qp(h=H, g=g, a=self.A, lbx=self.lo - U, ubx=self.hi - U,
                          lba=-self.dmax[rated] - mv[rated], uba=self.dmax[rated] - mv[rated])
        except RuntimeError:
            return None, None, None, False
        dU = np.asarray(sol["x"]).ravel()
        ok = bool(self.qp.stats().get("success", True)) and bool(np.isfinite(dU).all())
        return Y, G, dU, ok


__all__ = ["FD_STEP", "CasadiStep", "SimulatedPrediction", "SimulatedStep", "dead_time",
           "model_time", "move_qp", "rated_moves", "simulated_dead_time"]
