"""The full NMPC reference: the NEPSAC problem solved by Ipopt (CasADi Opti, multiple shooting).

Same model, disturbance filter, criterion, input structure (``Nu`` free moves, then hold),
limits and bookkeeping as :class:`~ideomotor_ctrl.controllers.nmpc.NEPSAC`; only the solver
differs.  The states ``X[0..N2]`` of the prediction are decision variables tied by the equality
constraints ``X[j+1] = F(X[j], u[k+j])`` (multiple shooting), with ``X[0]`` the model state.
The problem is built once with ``casadi.Opti`` and turned into a parametric function
(``Opti.to_function``) whose inputs are the parameters (model state, target, previous input)
and the initial guess; each tick warm-starts it from the previous solution shifted by one tick.

Measured (docs/plants.rst section 5): with *every* move free, Ipopt stalled on about 10 % of
heating-tank ticks (the output has kinks where the pipe-exit instant crosses a tick
boundary); the NEPSAC input structure (few free moves) is kept here for that reason and so that
the two forms solve the same problem.  A tick whose Ipopt run does not report success applies
the previous input (as NEPSAC does) and is counted in ``failures``.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..validation import check_int
from .nmpc import NEPSAC


class IpoptNMPC(NEPSAC):
    """NMPC with Ipopt on the NEPSAC problem (multiple shooting, warm-started).

    Parameters
    ----------
    model : Plant
        Prediction model with a CasADi form.
    ipopt_max_iter : int
        Ipopt's iteration cap per tick, ``>= 1``.
    **kwargs
        As :class:`NEPSAC` (``tol`` is Ipopt's ``tol``; ``qp_solver``, ``max_iter`` unused).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("rnn-converging", seed=1)
    >>> ctrl = IpoptNMPC(model=plant, N2=20, Nu=3, lam=0.1)
    >>> run = ic.simulate(plant, ctrl, 0.5, steps=100)
    >>> round(float(run.y[-1, 0]), 6), int(ctrl.report()["failures"])
    (0.5, 0)
    """

    def __init__(self, model, *, ipopt_max_iter: int = 200, tol: float = 1e-8, **kwargs):
        self.ipopt_max_iter = check_int("ipopt_max_iter", ipopt_max_iter, low=1)
        super().__init__(model, tol=tol, **kwargs)

    def _build(self) -> None:
        nu, nx, N2, Nu = self.n_u, self.n_x, self.N2, self.Nu
        opti = ca.Opti()
        X = opti.variable(nx, N2 + 1)
        U = opti.variable(nu, Nu)
        x0 = opti.parameter(nx)
        target = opti.parameter(self.n_y, N2 - self.N1 + 1)
        u_prev = opti.parameter(nu)
        opti.subject_to(X[:, 0] == x0)
        for j in range(N2):
            opti.subject_to(X[:, j + 1] == self.F(X[:, j], U[:, min(j, Nu - 1)]))
        ys, us = ca.DM(self._ys), ca.DM(self._us)
        cost = 0
        for j in range(self.N1, N2 + 1):
            err = (target[:, j - self.N1] - self.H(X[:, j])) / ys
            cost += ca.sumsqr(err)
        moves = ca.horzcat(U[:, 0] - u_prev, U[:, 1:] - U[:, :-1]) if Nu > 1 else U - u_prev
        for i in range(Nu):
            cost += self.lam * ca.sumsqr(moves[:, i] / us)
        opti.minimize(cost)
        for i in range(Nu):
            for m in range(nu):
                if np.isfinite(self._lo[m]):
                    opti.subject_to(U[m, i] >= self._lo[m])
                if np.isfinite(self._hi[m]):
                    opti.subject_to(U[m, i] <= self._hi[m])
                if np.isfinite(self.du_max[m]):
                    opti.subject_to(opti.bounded(-self.du_max[m], moves[m, i], self.du_max[m]))
        opti.solver("ipopt", {"print_time": False, "error_on_fail": False},
                    {"print_level": 0, "sb": "yes", "max_iter": self.ipopt_max_iter,
                     "tol": self.tol, "warm_start_init_point": "yes"})
        self._opti_fn = opti.to_function("nmpc_ipopt", [x0, target, u_prev, U, X], [U, X])

    def _state_guess(self, x, U) -> np.ndarray:
        """Warm start of the shooting states: the model's rollout from ``x`` under the warm-start
        moves ``U``.  A function of the explicit state only (no trajectory kept aside), so that
        python-control's copies of the controller and a resumed checkpoint solve the same
        problem from the same guess."""
        nu = self.n_u
        X = np.empty((self.n_x, self.N2 + 1))
        X[:, 0] = x
        for j in range(self.N2):
            i = min(j, self.Nu - 1)
            X[:, j + 1] = np.asarray(self.F(X[:, j], U[i * nu:(i + 1) * nu])).ravel()
        return X

    def _optimise(self, x, U, target, u_prev):
        nu, Nu = self.n_u, self.Nu
        X0 = self._state_guess(np.asarray(x, dtype=float), np.asarray(U, dtype=float))
        tgt = target.reshape(-1, self.n_y).T
        try:
            Us, _ = self._opti_fn(x, tgt, u_prev, U.reshape(Nu, nu).T, X0)
        except RuntimeError:
            return U, False, 0, False
        stats = self._opti_fn.stats()
        ok = bool(stats.get("success", False))
        iters = int(stats.get("iter_count", 0))
        Us = Us.full().T.ravel()
        if not ok or not np.isfinite(Us).all():
            return U, False, iters, False
        return Us, True, iters, True
