"""A NEPSAC-like nonlinear predictive controller on a model's CasADi equations or simulation.

EPSAC / NEPSAC (De Keyser, *Model based predictive control for linear systems*, UNESCO EOLSS
2003; De Keyser and Ionescu, "The disturbance model in model based predictive control", IEEE CCA
2003), as docs/plants.rst section 5 fixes it (the original texts are not available here):

- Model.  The controller simulates the plant's equations (:func:`casadi_functions`: the same
  code as the plant, dead time included, since the plant's state holds it) in parallel with the
  plant: ``x[k+1] = F(x[k], u[k])``.  The measurement is ``y = H(x) + n``.
- Disturbance.  ``n[k] = y[k] - H(x[k])`` is modelled as filtered white noise with the filter
  ``1 / (1 - q^-1)``, whose best prediction is ``n[k + j | k] = n[k]``: offset-free tracking of
  a constant reference whatever the model error.  ``noise_filter = c`` in ``[0, 1)`` low-passes
  ``n`` first (``n_f = c n_f + (1 - c) n``; 0 gives the pure form).
- Input.  ``Nu`` free moves ``U = (u[k], ..., u[k + Nu - 1])``, then held to the end of the
  horizon; ``U = U_base + dU``.
- Prediction.  ``Y = Y_base + G dU`` over ``j = N1 .. N2``, with ``Y_base`` the model's response
  to ``U_base`` and ``G = dY/dU`` from CasADi's derivatives at ``U_base``; for a model without a
  CasADi form (a user's nonlinear plant, an identified model) both by simulation, the original
  EPSAC scheme (:mod:`.epsac`), and the same QP (``prediction``).
- Criterion (normalised units, so that the weights do not depend on the plant's units)::

      J = sum_{j=N1}^{N2} ((R[k+j] - Y[k+j] - n) / y_scale)^2
          + lam sum_{i=0}^{Nu-1} ((u[k+i] - u[k+i-1]) / u_scale)^2

  with ``R`` the reference (the one given at tick ``k`` held over the horizon, or with
  ``look_ahead`` each previewed reference at its own tick; either optionally approached by
  EPSAC's first-order trajectory from ``y[k]``, ``ref_filter``), under ``u_min <= u <= u_max``
  and ``|u[k+i] - u[k+i-1]| <= du_max``: a bounded quadratic problem in ``dU`` solved by
  ``casadi.qpsol`` (``daqp`` or ``qrqp``, both shipped in the CasADi wheel).  A ridge of
  ``1e-10`` times the Hessian's largest diagonal keeps it strictly convex when moves have no
  effect within the horizon.
- Iteration (NEPSAC): ``U_base <- U_base + dU`` until ``max |dU / u_scale| <= tol``, or until
  the linearisation is seen to be exact (the prediction at the new base equals ``Y_base + G dU``
  and ``G`` is unchanged, to round-off: then the next QP would return ``dU = 0``; this is what
  makes a linear plant converge in one iteration), capped at ``max_iter``.
- Warm start: ``U_base`` of a tick is the previous tick's solution shifted by one move.

Choices where the sources are silent: the QP's bounds are moved inward by ``1e-9`` of their
magnitude, so that the base never sits exactly on the kink of the plant's own input clipping
(where CasADi's derivative of ``fmin`` is 1/2); ``N1`` defaults to the plant's dead time ``d``
(the first output an input can change, found from the structural sparsity of the CasADi
Jacobian) and ``N2`` to ``d + 30``.

Failure.  If the QP solver reports failure in the first iteration of a tick, the controller
applies the previous input (documented fallback; never NaN) and counts the failure; in a later
iteration it keeps the last successful base.  After ``max_failures`` failed ticks in a row it
raises :class:`SolverFailure` (a ``ControllerFault`` with ``status = "solver-failed"``).
``signals()`` gives ``solver_ok``, ``iterations``, ``converged``, ``failures`` (cumulative) and
:meth:`NEPSAC.report` a summary of the run.

python-control.  The adapter calls ``output(y, r)`` several times per tick, then ``step``: each
distinct ``(state, y, r)`` is solved once and cached (the last few keys).

Units: ``step``/``output`` speak the normalised signals ``simulate`` gives (the model's
``scaling``); inside, everything is in the model's physical units, and ``u_min``, ``u_max``,
``du_max`` and ``u0`` are physical too.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..plants.casadi_form import casadi_functions
from ..state import StateVector
from ..validation import check_choice, check_int, check_plant, check_real, check_vector
from .base import ControllerFault, StatefulController
from .epsac import (
    CasadiStep,
    SimulatedStep,
    dead_time,
    model_time,
    move_qp,
    rated_moves,
    simulated_dead_time,
)

QP_SOLVERS = ("daqp", "qrqp", "osqp", "qpoases", "proxqp")
PREDICTIONS = ("auto", "casadi", "simulation")


class SolverFailure(ControllerFault):
    """NEPSAC's QP failed on ``max_failures`` ticks in a row: ``status = "solver-failed"``."""

    status = "solver-failed"


class NEPSAC(StatefulController):
    """NEPSAC-like NMPC with the plant's equations as prediction model.

    Parameters
    ----------
    model : Plant
        The prediction model (a plant of the package: it must have a CasADi form).  Its
        ``scaling`` maps the normalised ``y``, ``r``, ``u`` of ``step`` to physical units.
    N1, N2 : int, optional
        First and last predicted output in the criterion; defaults ``d`` and ``d + 30``
        (``d``: the dead time).  ``1 <= N1 <= N2`` and ``N2 >= d``.
    Nu : int
        Free moves, ``1 <= Nu <= N2``.
    lam : float
        Weight of the (normalised) input moves, ``>= 0``.
    u_min, u_max : float or array_like, optional
        Input limits, physical; default the model's.  ``u_min <= u_max``.
    du_max : float or array_like, optional
        Largest move per tick, physical, ``> 0`` (default none).
    tol : float
        Stop when the largest normalised increment is below it, ``> 0``.
    max_iter : int
        Iterations per tick, ``>= 1``.
    qp_solver : {"daqp", "qrqp", "osqp", "qpoases", "proxqp"}
        ``casadi.qpsol`` plugin.
    ref_filter : float
        ``alpha`` of the reference trajectory ``R[k+j] = alpha^j y[k] + (1 - alpha^j) r``, in
        ``[0, 1)`` (0: the reference itself).
    noise_filter : float
        Low-pass of the disturbance estimate, in ``[0, 1)`` (0: the pure ``1/(1 - q^-1)``).
    preview : int, optional
        Ticks of reference preview asked of ``simulate``, ``>= 0`` (``None``: 0, or ``N2``
        with ``look_ahead``): the ``r`` given at tick ``k`` is ``r[k + preview]``, held over
        the horizon without ``look_ahead``.
    look_ahead : bool
        True: each previewed reference at its own tick (EPSAC's ``R[k + j]``): the last ``p =
        preview >= 1`` references given are kept and ``y[k + j]`` aims at ``r[k + min(j,
        p)]``; until ``p`` have been given, the first stands in for the rest.  False (the
        default): the given ``r`` is held, which lags a moving reference (:meth:`for_tracking`).
    prediction : {"auto", "casadi", "simulation"}
        ``Y_base`` and ``G`` from the model's CasADi form, or by simulation (:mod:`.epsac`);
        ``auto`` (default): CasADi where the model has that form.
    max_failures : int
        Failed ticks in a row, ``>= 1``, after which :class:`SolverFailure` is raised; default 20.
    x0 : array_like, optional
        Initial model state (default ``model.x0``).
    u0 : float or array_like, optional
        Input before the first tick, physical (default the scaling's ``u_offset``, clipped).
    seed : optional
        Unused (deterministic); accepted for the registry.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("rnn-converging", seed=1)
    >>> ctrl = ic.NEPSAC(model=plant, N2=20, Nu=3, lam=0.1)
    >>> run = ic.simulate(plant, ctrl, 0.5, steps=100)
    >>> round(float(run.y[-1, 0]), 6), int(ctrl.report()["failures"])
    (0.5, 0)
    """

    signal_units = {"disturbance": None}

    def __init__(self, model, *, N1: int | None = None, N2: int | None = None, Nu: int = 3,
                 lam: float = 0.01, u_min=None, u_max=None, du_max=None, tol: float = 1e-4,
                 max_iter: int = 10, qp_solver: str = "daqp", ref_filter: float = 0.0,
                 noise_filter: float = 0.0, preview: int | None = None,
                 look_ahead: bool = False, prediction: str = "auto", max_failures: int = 20,
                 x0=None, u0=None, seed=None):
        check_plant("model", model)
        self.prediction = check_choice("prediction", prediction, PREDICTIONS)
        self.max_failures = check_int("max_failures", max_failures, low=1)
        self.F = self.H = None
        if self.prediction != "simulation":
            try:
                self.F, self.H = casadi_functions(model)
            except TypeError as exc:
                if self.prediction == "casadi":
                    raise TypeError(f"NEPSAC needs a model with a CasADi form: {exc}") from exc
        self.simulated = self.F is None
        self.model = model
        self.n_x, self.n_u, self.n_y = model.n_x, model.n_u, model.n_y
        self.n_r = self.n_y
        self.seed = seed
        self.delay = simulated_dead_time(model) if self.simulated else dead_time(model)
        d = self.delay
        self.N2 = check_int("N2", d + 30 if N2 is None else N2, low=1)
        if self.N2 < d:
            raise ValueError(f"N2={self.N2} is shorter than the plant's dead time d={d}: no input "
                             f"can change the predicted outputs; need N2 >= {d}")
        self.N1 = check_int("N1", min(d, self.N2) if N1 is None else N1, low=1, high=self.N2)
        self.Nu = check_int("Nu", Nu, low=1, high=self.N2)
        self.look_ahead = bool(look_ahead)
        default = self.N2 if self.look_ahead else 0
        self.preview = check_int("preview", default if preview is None else preview,
                                 low=1 if self.look_ahead else 0)
        self.lam = check_real("lam", lam, low=0.0)
        self.tol = check_real("tol", tol, low=0.0, low_open=True)
        self.max_iter = check_int("max_iter", max_iter, low=1)
        self.qp_solver = check_choice("qp_solver", qp_solver, QP_SOLVERS)
        self.ref_filter = check_real("ref_filter", ref_filter, low=0.0, high=1.0, high_open=True)
        self.noise_filter = check_real("noise_filter", noise_filter, low=0.0, high=1.0,
                                       high_open=True)
        self.u_min = self._vec("u_min", model.u_min if u_min is None else u_min, inf_ok=True)
        self.u_max = self._vec("u_max", model.u_max if u_max is None else u_max, inf_ok=True)
        if np.any(self.u_min > self.u_max):
            raise ValueError(f"u_min={self.u_min} exceeds u_max={self.u_max}: infeasible "
                             f"limits, need u_min <= u_max")
        self.du_max = self._vec("du_max", np.inf if du_max is None else du_max, inf_ok=True)
        if np.any(self.du_max <= 0):
            raise ValueError(f"du_max={self.du_max} must be > 0")
        sc = model.scaling
        self.x0 = np.array(model.x0 if x0 is None else x0, dtype=float)
        if self.x0.shape != (self.n_x,):
            raise ValueError(f"x0 has shape {self.x0.shape}: the model has {self.n_x} states")
        if not np.all(np.isfinite(self.x0)):
            raise ValueError(f"x0={self.x0.tolist()} has non-finite entries: allowed finite "
                             "model states")
        u0 = np.clip(sc.u_offset if u0 is None else self._vec("u0", u0), self.u_min, self.u_max)
        self.u0 = u0
        self._ys, self._us = np.abs(sc.y_scale), np.abs(sc.u_scale)
        margin = 1e-9 * np.maximum(1.0, np.abs(np.where(np.isfinite(self.u_min), self.u_min, 0)))
        self._lo = np.where(np.isfinite(self.u_min), self.u_min + margin, -np.inf)
        margin = 1e-9 * np.maximum(1.0, np.abs(np.where(np.isfinite(self.u_max), self.u_max, 0)))
        self._hi = np.where(np.isfinite(self.u_max), self.u_max - margin, np.inf)
        self._hi = np.maximum(self._hi, self._lo)
        self.n_v = self.Nu * self.n_u
        self._us_moves = np.tile(self._us, self.Nu)  # the action scale of each free move
        self._horizon = np.arange(self.N1, self.N2 + 1)  # j = N1 .. N2
        self._ahead_index = np.minimum(self._horizon, max(self.preview, 1)) - 1
        self._build()
        layout = {"x_model": (self.n_x,), "u_prev": (self.n_u,), "U": (self.Nu, self.n_u),
                  "n_f": (self.n_y,), "started": (), "ticks": (), "failures": (),
                  "iterations": (), "unconverged": (), "failing": ()}
        if self.look_ahead:  # r[k + 1 .. k + preview], physical: the references given so far
            layout["r_ahead"] = (self.preview, self.n_y)
        self.state = StateVector(layout)
        self._cache: dict[bytes, tuple] = {}
        self.reset()

    @classmethod
    def for_tracking(cls, model, *, horizon: int = 30, lam: float = 0.01, **kwargs) -> NEPSAC:
        """The controller set up to follow a reference known ahead: the ``horizon + 1`` outputs
        after the dead time ``d`` in the criterion (``N1 = d``, ``N2 = d + horizon``), every
        move that reaches one of them free (``Nu = horizon + 1``) and ``look_ahead``.

        A moving reference needs both (docs/plants.rst section 5;
        ``test_a_moving_reference_needs_the_look_ahead_and_every_move_free``); a plant with an
        unstable zero a horizon far past it (``horizon=149, lam=1`` on the linear oscillator).

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> ctrl = NEPSAC.for_tracking(ic.plants.make("rnn-delayed", seed=0), horizon=10)
        >>> ctrl.N1, ctrl.N2, ctrl.Nu, ctrl.preview
        (51, 61, 11, 61)
        """
        horizon = check_int("horizon", horizon, low=0)
        d = dead_time(model)
        return cls(model, N1=d, N2=d + horizon, Nu=horizon + 1, lam=lam, look_ahead=True,
                   **kwargs)

    def _vec(self, name, value, inf_ok=False) -> np.ndarray:  # noqa: D102
        arr = np.broadcast_to(np.asarray(value, dtype=float), (self.n_u,)).copy()
        if np.isnan(arr).any() or (not inf_ok and not np.isfinite(arr).all()):
            raise ValueError(f"{name}={value!r} has non-finite entries")
        return arr

    # --- the problem, built once ---------------------------------------------------------------
    def _rollout(self, x, U):
        """Predicted outputs ``N1 .. N2`` (stacked) from state ``x`` and free moves ``U``."""
        ys = []
        for j in range(self.N2):
            i = min(j, self.Nu - 1)
            x = self.F(x, U[i * self.n_u:(i + 1) * self.n_u])
            if j + 1 >= self.N1:
                ys.append(self.H(x))
        return ca.vertcat(*ys)

    def _build(self) -> None:
        """The step of one NEPSAC iteration, built once: on the CasADi form
        (:class:`.epsac.CasadiStep`) or by simulation (:class:`.epsac.SimulatedStep`), with
        the bounded QP of ``qp_solver`` (:func:`.epsac.move_qp`)."""
        D = np.eye(self.n_v) - np.eye(self.n_v, k=-self.n_u)  # U_i - U_{i-1}, U_{-1} = u_prev
        rated = rated_moves(self.du_max, self.Nu, self.qp_solver)
        qp = move_qp(self.qp_solver, self.n_v, D[rated])
        if self.simulated:
            self._step = SimulatedStep(self.model, self, qp, D, rated)
        else:
            self._step = CasadiStep(self._rollout, self, qp, D, rated)

    def _time(self) -> float:
        """The model's time at this tick (``ticks * dt``)."""
        return model_time(self.model, self.state.get("ticks"))

    def _time_kw(self) -> dict:
        """``{"t": ...}`` for a time-varying model, else nothing."""
        return {"t": self._time()} if getattr(self.model, "time_varying", False) else {}

    # --- bookkeeping ---------------------------------------------------------------------------
    def reset(self) -> None:
        """Model state back to ``x0``, previous input ``u0``, counters to zero."""
        s = self.state
        s.flat[...] = 0.0
        s.x_model[...] = self.x0
        s.u_prev[...] = self.u0
        s.U[...] = self.u0
        self._cache.clear()
        self._signals: dict[str, np.ndarray] = {}

    def frozen(self):
        """NEPSAC does not learn: itself (its state is the model state and the plan)."""
        return self

    def signals(self) -> dict[str, np.ndarray]:
        """Last tick: ``solver_ok``, ``iterations``, ``converged``, ``failures`` (cumulative),
        ``disturbance`` (``n``, physical) and ``prediction`` (model output ``H(x[k])``)."""
        return self._signals

    def report(self) -> dict[str, float]:
        """Ticks run, QP failures, mean iterations per tick, ticks that hit ``max_iter``."""
        s = self.state
        ticks = s.get("ticks")
        return {"ticks": ticks, "failures": s.get("failures"),
                "mean_iterations": s.get("iterations") / ticks if ticks else 0.0,
                "unconverged": s.get("unconverged")}

    @property
    def params(self) -> dict:
        """The horizons and weights (to record beside results)."""
        return {"N1": self.N1, "N2": self.N2, "Nu": self.Nu, "lam": self.lam, "tol": self.tol,
                "max_iter": self.max_iter, "qp_solver": self.qp_solver, "dead_time": self.delay,
                "du_max": self.du_max.tolist(), "ref_filter": self.ref_filter,
                "noise_filter": self.noise_filter,
                "preview": self.preview, "look_ahead": self.look_ahead,
                "prediction": "simulation" if self.simulated else "casadi",
                "max_failures": self.max_failures}

    # --- one tick -------------------------------------------------------------------------------
    def _ahead(self, r) -> np.ndarray | None:
        """With ``look_ahead``: ``r[k + 1 .. k + p]`` (physical, ``p = preview``) once ``r =
        r[k + p]`` is given, the stored references shifted by one tick (``None`` without
        look-ahead)."""
        if not self.look_ahead:
            return None
        if self.state.get("started") == 0:
            return np.tile(r, (self.preview, 1))
        return np.vstack([self.state.r_ahead[1:], r[None, :]])

    def _reference(self, y, r, ahead) -> np.ndarray:
        """``R[k + j]``, ``j = N1 .. N2`` (stacked): ``r`` held, or the look-ahead's
        ``r[k + min(j, p)]``, approached from ``y[k]`` with ``ref_filter``."""
        j = self._horizon[:, None]
        R = (np.broadcast_to(r, (j.size, self.n_y)) if ahead is None
             else ahead[self._ahead_index])
        if self.ref_filter == 0.0:
            return np.ravel(R)
        a = self.ref_filter ** j
        return (a * y + (1 - a) * R).ravel()

    def _call(self, x, U, target, u_prev):
        """One linearisation and QP: ``(Y_base, G, dU, ok)``."""
        return self._step(x, U, target, u_prev, self._time())

    def _optimise(self, x, U, target, u_prev):
        """NEPSAC iterations from the warm start ``U``: ``(U, solver_ok, iterations, converged)``.

        ``iterations`` counts the QP increments applied to the base; the stop test after an
        increment uses the next linearisation (computed in the same call as its QP).
        """
        Y, G, dU, ok = self._call(x, U, target, u_prev)
        if not ok:
            return U, False, 0, False
        its = 0
        while True:
            U = U + dU
            its += 1
            if np.max(np.abs(dU) / self._us_moves) <= self.tol:
                return U, True, its, True
            if its >= self.max_iter:
                return U, True, its, False
            Y2, G2, dU2, ok = self._call(x, U, target, u_prev)
            if not ok:  # keep the last successful base
                return U, True, its, False
            lin = Y + G @ dU
            if (np.max(np.abs(Y2 - lin)) <= 1e-10 * (1.0 + np.max(np.abs(Y2)))
                    and np.max(np.abs(G2 - G)) <= 1e-10 * (1.0 + np.max(np.abs(G)))):
                return U + dU2, True, its, True  # exact linearisation: dU2 is round-off
            Y, G, dU = Y2, G2, dU2

    def _solve(self, y, r):
        """Everything a tick decides, without changing the state (cached by key)."""
        s = self.state
        key = s.flat.tobytes() + y.tobytes() + r.tobytes()
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        sc = self.model.scaling
        y_phys = sc.physical_y(y)
        r_phys = sc.physical_y(r)
        x = s.x_model.copy()
        u_prev = s.u_prev.copy()
        prediction = np.asarray(self.model.output(x, **self._time_kw()), dtype=float).ravel()
        n = y_phys - prediction
        started = s.get("started") > 0
        n_f = self.noise_filter * s.n_f + (1 - self.noise_filter) * n if started else n
        ahead = self._ahead(r_phys)
        target = self._reference(y_phys, r_phys, ahead) - np.tile(n_f, self.N2 - self.N1 + 1)
        U0 = np.vstack([s.U[1:], s.U[-1:]]) if started else s.U.copy()
        U0 = np.clip(U0, self._lo, self._hi).ravel()
        U, ok, iters, converged = self._optimise(x, U0, target, u_prev)
        u = U[: self.n_u].copy() if ok else u_prev.copy()
        if not np.isfinite(u).all():
            u, ok = u_prev.copy(), False
        result = (u, U.reshape(self.Nu, self.n_u), n_f, n, ok, iters, converged, ahead,
                  prediction)
        if len(self._cache) >= 4:
            self._cache.pop(next(iter(self._cache)))
        self._cache[key] = result
        return result

    @staticmethod
    def _inputs(y, r, n_y):
        y = check_vector(y, n_y, "y", "NEPSAC", "n_y, one per plant output")
        r = check_vector(r, n_y, "r", "NEPSAC", "one per plant output")
        if not (np.isfinite(y).all() and np.isfinite(r).all()):
            raise ControllerFault(f"NEPSAC got a non-finite input y={y}, r={r}")
        return y, r

    def output(self, y, r) -> np.ndarray:
        """The normalised action of the coming tick; solves once per distinct (state, y, r)."""
        y, r = self._inputs(y, r, self.n_y)
        return self.model.scaling.normalise_u(self._solve(y, r)[0])

    def step(self, y, r) -> np.ndarray:
        """One tick: solve (or reuse the cached solution), advance the model, return ``u[k]``."""
        y, r = self._inputs(y, r, self.n_y)
        u, U, n_f, n, ok, iters, converged, ahead, prediction = self._solve(y, r)
        s = self.state
        if ahead is not None:
            s.r_ahead[...] = ahead
        s.x_model[...] = self.model.update(s.x_model.copy(), u, **self._time_kw())
        s.u_prev[...] = u
        s.U[...] = U if ok else u
        s.n_f[...] = n_f
        s.set("started", 1.0)
        s.set("ticks", s.get("ticks") + 1)
        s.set("iterations", s.get("iterations") + iters)
        s.set("failures", s.get("failures") + (not ok))
        s.set("failing", 0.0 if ok else s.get("failing") + 1)
        s.set("unconverged", s.get("unconverged") + (not converged))
        self._signals = {"solver_ok": np.array([float(ok)]), "iterations": np.array([iters]),
                         "converged": np.array([float(converged)]),
                         "failures": np.array([s.get("failures")]), "disturbance": n,
                         "prediction": prediction}
        if s.get("failing") >= self.max_failures:
            raise SolverFailure(f"NEPSAC: the QP solver ({self.qp_solver}) failed on "
                                f"{self.max_failures} ticks in a row ({s.get('failures'):.0f} "
                                f"failed ticks in all)")
        return self.model.scaling.normalise_u(u)

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(model={self.model.name!r}, N1={self.N1}, N2={self.N2}, "
                f"Nu={self.Nu}, lam={self.lam:g})")
