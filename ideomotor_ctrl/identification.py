"""System identification for a model-based controller: an excitation experiment and a fitted
(N)ARX model with its order chosen by validation (numpy and scipy only).

Experiment.  :func:`excitation` is the signal applied to the plant for the first ``ticks``
ticks, in normalised action units: the IDRNN's warm-up babbling (AR(1) ``a[k+1] = c a[k] +
sqrt(1 - c^2) amplitude e[k]``, stationary std ``amplitude``, defaults 1 and 0.9) or a PRBS
(``+-amplitude``, each level held ``hold`` ticks with probability 1/2 of a switch).

Model.  A polynomial ARX model (NARX) predicts ``y[k + 1]`` from the regressors::

    phi[k] = (y[k], ..., y[k - na + 1], u[k + 1 - nk], ..., u[k + 2 - nk - nb])

as ``y[k + 1] = theta . m(phi[k])`` with ``m`` the monomials of ``phi`` (scaled by the
experiment's mean and std) up to ``degree`` (1: ARX, affine; 2: every product of two; 3: the
quadratic ones and the cubes), fitted by least squares on the one-step equation error.
``nk >= 1`` is the dead time in ticks.  The model is a discrete-time system whose state holds
the past outputs and inputs it needs, written against the ``ops`` namespace
(:mod:`ideomotor_ctrl.ops`), so it has a CasADi form like the package's plants.

Order.  :func:`identify` fits every candidate ``(na, nb, nk, degree)`` on the first part of
the experiment (``1 - validation``) and scores it by its simulation error on the rest, in
windows of ``horizon`` ticks each started from the measured outputs (a predictive
controller's use of it; ``fit_error``: the RMS error divided by the std of the held-out
output); the smallest
model within 5 % (and 1e-6) of the best score wins and is refitted on the whole experiment.
``nk`` is first chosen over ``1 .. max_delay`` by the held-out one-step prediction error of the
model ``(2, 2, nk, max(degrees))`` (robust where no linear model simulates well).

Examples
--------
>>> import numpy as np
>>> rng = np.random.default_rng(0)
>>> u = excitation("prbs", 400, rng)
>>> y = np.zeros(401)
>>> for k in range(400):
...     y[k + 1] = 0.8 * y[k] + 0.5 * u[k]
>>> fit = identify(u, y, degrees=(1,))
>>> fit.model.orders, round(fit.fit_error, 8)
((1, 1, 1, 1), 0.0)
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter

from .ops import NUMPY
from .validation import check_choice, check_int, check_real

EXCITATIONS = ("babble", "prbs")


def excitation(kind: str, ticks: int, rng: np.random.Generator, *, amplitude: float = 1.0,
               coefficient: float = 0.9, hold: int = 5) -> np.ndarray:
    """The identification signal ``(ticks,)`` in normalised action units (module docstring).

    Parameters
    ----------
    kind : {"babble", "prbs"}
        AR(1) babbling (the IDRNN's warm-up) or a pseudo-random binary sequence.
    ticks : int
        Length ``>= 1``.
    rng : numpy.random.Generator
        The random stream.
    amplitude : float
        Stationary std (babble) or level (PRBS), ``> 0``; default 1.
    coefficient : float
        AR(1) coefficient in ``[0, 1)``; default 0.9.
    hold : int
        PRBS: ticks ``>= 1`` between chances to switch; default 5.

    Examples
    --------
    >>> excitation("prbs", 6, np.random.default_rng(0), hold=2).tolist()
    [1.0, 1.0, -1.0, -1.0, 1.0, 1.0]
    """
    kind = check_choice("kind", kind, EXCITATIONS)
    ticks = check_int("ticks", ticks, low=1)
    amplitude = check_real("amplitude", amplitude, low=0.0, low_open=True)
    if kind == "babble":
        c = check_real("coefficient", coefficient, low=0.0, high=1.0, high_open=True)
        e = rng.standard_normal(ticks) * amplitude * math.sqrt(1.0 - c * c)
        a = lfilter([1.0], [1.0, -c], e, zi=[c * amplitude * rng.standard_normal()])[0]
        return np.asarray(a, dtype=float)
    hold = check_int("hold", hold, low=1)
    n = -(-ticks // hold)
    flips = rng.random(n) < 0.5
    levels = amplitude * np.where(np.cumsum(flips) % 2 == 0, 1.0, -1.0)
    return np.repeat(levels, hold)[:ticks]


class UnitScaling:
    """The scaling that changes nothing (the model's default ``scaling``: one output, one
    input), with the methods of :class:`~ideomotor_ctrl.plants.Scaling`.

    Examples
    --------
    >>> UnitScaling().normalise_u([2.0]).tolist()
    [2.0]
    """

    y_offset = u_offset = np.zeros(1)
    y_scale = u_scale = np.ones(1)
    is_identity = True

    def normalise_y(self, y):
        """Unchanged."""
        return np.asarray(y, dtype=float)

    physical_y = physical_u = normalise_u = normalise_y


def _monomials(n: int, degree: int) -> list[tuple[int, ...]]:
    """Index tuples of the monomials of ``n`` regressors: the constant, the linear terms, and
    for ``degree >= 2`` the products of two, for ``degree = 3`` the cubes."""
    terms: list[tuple[int, ...]] = [(), *((i,) for i in range(n))]
    if degree >= 2:
        terms += list(itertools.combinations_with_replacement(range(n), 2))
    if degree >= 3:
        terms += [(i, i, i) for i in range(n)]
    return terms


class NARXModel:
    """A fitted polynomial ARX model as a discrete-time system (module docstring).

    State ``x[k] = (y[k], ..., y[k - na + 1], u[k - 1], ..., u[k - m])``, ``m = nk + nb - 2``
    past inputs; ``output(x) = x[0]``; ``update`` clips ``u`` to ``[u_min, u_max]`` first.
    The attributes a predictive controller reads (``n_x``, ``n_u``, ``n_y``, ``x0``,
    ``u_min``, ``u_max``, ``scaling``, ``dt``, ``name``) are those of a plant.

    Parameters
    ----------
    orders : tuple of int
        ``(na, nb, nk, degree)``: ``na, nb >= 1``, ``nk >= 1``, ``degree`` in 1..3.
    theta : ndarray
        Coefficients of the monomials (:func:`identify` computes them).
    centre, spread : ndarray
        Mean and std of ``(y, u)`` in the experiment: the regressors' scaling.
    u_min, u_max : float
        Input limits (physical), ``-inf``/``inf`` for none.
    scaling : object, optional
        The plant's :class:`~ideomotor_ctrl.plants.Scaling` (what the controller is given).
    dt : float or True
        Sampling time of the experiment.
    name : str
        Model name.
    phi_range : tuple of ndarray, optional
        Lowest and highest value of each scaled regressor in the experiment: the factors of
        the monomials of degree 2 and 3 are clipped to it, so that outside the range the
        experiment visited the model extrapolates linearly (a polynomial's higher terms
        otherwise grow without bound there).  Default: no clipping.

    Examples
    --------
    >>> m = NARXModel((1, 1, 1, 1), np.array([0.0, 0.5, 0.25]), np.zeros(2), np.ones(2))
    >>> m.update(np.array([1.0]), [2.0]).tolist(), m.coefficients()
    ([1.0], {'a': [0.5], 'b': [0.25], 'c': 0.0})
    """

    def __init__(self, orders, theta, centre, spread, *, u_min: float = -math.inf,
                 u_max: float = math.inf, scaling=None, dt=True, name: str = "narx",
                 phi_range=None):
        na, nb, nk, degree = (int(v) for v in orders)
        check_int("na", na, low=1)
        check_int("nb", nb, low=1)
        check_int("nk", nk, low=1)
        check_int("degree", degree, low=1, high=3)
        self.orders = (na, nb, nk, degree)
        self.terms = _monomials(na + nb, degree)
        self.theta = np.asarray(theta, dtype=float).ravel()
        self._theta = self.theta.tolist()
        if self.theta.size != len(self.terms):
            raise ValueError(f"theta has {self.theta.size} entries: orders {self.orders} need "
                             f"{len(self.terms)}")
        self.centre, self.spread = np.asarray(centre, float), np.asarray(spread, float)
        self._norm = tuple(float(v) for v in (*self.centre, *self.spread))  # cy, cu, sy, su
        self.n_past = nk + nb - 2
        self.x0 = np.zeros(na + self.n_past)
        self.u_min, self.u_max = np.array([u_min], float), np.array([u_max], float)
        self._clipped = bool(np.isfinite(self.u_min).any() or np.isfinite(self.u_max).any())
        self.scaling = UnitScaling() if scaling is None else scaling
        self.dt, self.name = dt, name
        self.n_u = self.n_y = 1
        self.output_names, self.input_names = ["y"], ["u"]
        self.phi_range = (None if phi_range is None else
                          tuple(np.asarray(v, float).tolist() for v in phi_range))

    @property
    def n_x(self) -> int:
        """Number of states (past outputs and inputs)."""
        return int(self.x0.size)

    def _regressors(self, x, u):
        """``phi`` scaled, as a list of scalars (numpy floats or CasADi symbols)."""
        na, nb, nk, _ = self.orders
        cy, cu, sy, su = self._norm
        ys = [(x[i] - cy) / sy for i in range(na)]
        us = []
        for lag in range(nk - 1, nk + nb - 1):
            value = u[0] if lag == 0 else x[na + lag - 1]
            us.append((value - cu) / su)
        return ys + us

    def predict_next(self, x, u, ops=NUMPY):
        """``y[k + 1]`` from the state ``x[k]`` and the applied input ``u[k]``."""
        phi = self._regressors(x, u)
        inside = phi
        if self.phi_range is not None and len(self.terms) > 1 + len(phi):
            low, high = self.phi_range
            inside = [ops.fmin(ops.fmax(p, lo), hi) for p, lo, hi in zip(phi, low, high,
                                                                          strict=True)]
        total = 0.0
        for coef, term in zip(self._theta, self.terms, strict=True):
            value = coef
            factors = phi if len(term) == 1 else inside
            for i in term:
                value = value * factors[i]
            total = total + value
        return self._norm[0] + self._norm[2] * total

    def update(self, x, u, ops=NUMPY, t: float = 0.0):
        """Next state from ``x[k]`` and ``u[k]`` (clipped to the limits)."""
        na = self.orders[0]
        if self._clipped:
            u = ops.clip(u, self.u_min, self.u_max)
        parts = [self.predict_next(x, u, ops)]
        parts += [x[i] for i in range(na - 1)]
        if self.n_past:
            parts += [u[0]] + [x[na + i] for i in range(self.n_past - 1)]
        return ops.concat(parts)

    def output(self, x, ops=NUMPY, t: float = 0.0):
        """``y[k] = x[0]``."""
        return ops.concat([x[0]])

    def state_from(self, y_past, u_past) -> np.ndarray:
        """The state at tick ``k`` from the outputs ``y[.. k]`` and inputs ``u[.. k - 1]``
        (newest last; at least ``na`` and ``nk + nb - 2`` of them)."""
        na = self.orders[0]
        y_past, u_past = np.asarray(y_past, float), np.asarray(u_past, float)
        x = np.empty(self.n_x)
        x[:na] = y_past[::-1][:na]
        x[na:] = u_past[::-1][: self.n_past]
        return x

    def simulate(self, u, y_start) -> np.ndarray:
        """Free-run outputs ``y[0 .. len(u)]`` under the inputs ``u``, started from the
        measured ``y_start`` (``max(na, nk + nb - 1)`` outputs, whose first inputs are taken
        from ``u``); non-finite or far-off values end as ``inf``."""
        na, nb, nk, degree = self.orders
        u = np.asarray(u, float)
        start = len(y_start)
        y = np.full(len(u) + 1, np.inf)
        y[:start] = y_start
        if degree == 1:  # linear: a filter
            return _linear_simulate(self, u, y, start)
        bound = 1e3 * (abs(self.centre[0]) + self.spread[0])
        for k in range(start - 1, len(u)):
            x = self.state_from(y[: k + 1], u[:k])
            y[k + 1] = self.predict_next(x, u[k : k + 1])
            if not abs(y[k + 1]) < bound:
                y[k + 1:] = np.inf
                break
        return y

    def coefficients(self) -> dict:
        """ARX models (``degree = 1``): ``a`` (outputs), ``b`` (inputs from ``u[k + 1 - nk]``
        on) and the constant ``c`` of ``y[k + 1] = a . y_past + b . u_past + c`` in physical
        units."""
        na, nb, _, degree = self.orders
        if degree != 1:
            raise ValueError(f"coefficients() is for ARX models (degree 1), not degree {degree}")
        (cy, cu), (sy, su) = self.centre, self.spread
        a = self.theta[1 : 1 + na]
        b = self.theta[1 + na :] * sy / su
        c = cy + sy * self.theta[0] - float(np.sum(a)) * cy - float(np.sum(b)) * cu
        return {"a": a.tolist(), "b": b.tolist(), "c": float(c)}


def _linear_simulate(model: NARXModel, u, y, start) -> np.ndarray:
    coef = model.coefficients()
    a, b, c = np.array(coef["a"]), np.array(coef["b"]), coef["c"]
    na, nb, nk, _ = model.orders
    for k in range(start - 1, len(u)):
        yp = y[max(0, k - na + 1): k + 1][::-1]
        lags = [k + 1 - nk - j for j in range(nb)]
        up = np.array([u[i] if 0 <= i < len(u) else u[0] for i in lags])
        y[k + 1] = a[: len(yp)] @ yp + b @ up + c
        if not np.isfinite(y[k + 1]) or abs(y[k + 1]) > 1e12:
            y[k + 1:] = np.inf
            break
    return y


@dataclass(frozen=True)
class Identification:
    """The outcome of :func:`identify`: the chosen ``model``, its ``fit_error`` (free-run RMS
    error over the std of the held-out output, on the held-out part), and every candidate's
    ``(orders, fit_error)`` in ``scores``.

    Examples
    --------
    >>> Identification(model=None, fit_error=0.1, scores=()).fit_error
    0.1
    """

    model: NARXModel
    fit_error: float
    scores: tuple


def _design(y, u, orders, centre, spread):
    """The regressor matrix (monomials) and the targets ``y[k + 1]`` of every usable ``k``."""
    na, nb, nk, degree = orders
    terms = _monomials(na + nb, degree)
    first = max(na - 1, nk + nb - 2)
    ks = np.arange(first, len(u))
    cols = [(y[ks - i] - centre[0]) / spread[0] for i in range(na)]
    cols += [(u[ks + 1 - nk - j] - centre[1]) / spread[1] for j in range(nb)]
    phi = np.column_stack(cols)
    M = np.column_stack([np.prod(phi[:, list(t)], axis=1) if t else np.ones(len(ks))
                         for t in terms])
    return M, (y[ks + 1] - centre[0]) / spread[0], phi


def _fit(y, u, orders, centre, spread, ridge, **model_kw) -> NARXModel:
    M, target, phi = _design(y, u, orders, centre, spread)
    if ridge > 0:
        n = M.shape[1]
        M = np.vstack([M, math.sqrt(ridge * len(target)) * np.eye(n)])
        target = np.concatenate([target, np.zeros(n)])
    theta = np.linalg.lstsq(M, target, rcond=None)[0]
    return NARXModel(orders, theta, centre, spread, phi_range=(phi.min(0), phi.max(0)),
                     **model_kw)


def _score(model: NARXModel, y, u, start: int, horizon: int) -> float:
    """Error of the ``horizon``-step-ahead simulations over ``y[start:]``, each window
    started from the measured outputs before it, divided by the std of ``y[start:]``."""
    na, nb, nk, _ = model.orders
    lead = max(na, nk + nb - 1)
    errs = []
    for first in range(start, len(u), horizon):
        last = min(first + horizon, len(u) + 1)
        y_sim = model.simulate(u[first - lead: last - 1], y[first - lead: first])
        errs.append(y_sim[lead:] - y[first:last])
    err = np.concatenate(errs)
    spread = float(np.std(y[start:])) or 1.0
    value = float(np.sqrt(np.mean(err**2))) / spread
    return value if math.isfinite(value) else math.inf


def identify(u, y, *, na=(1, 2, 3), nb=(1, 2, 3), degrees=(1, 2, 3), max_delay: int = 30,
             validation: float = 0.3, horizon: int = 30, ridge: float = 1e-12,
             u_min: float = -math.inf, u_max: float = math.inf, scaling=None, dt=True,
             name: str = "narx") -> Identification:
    """Fit a (N)ARX model to an experiment, its order chosen by validation (module docstring).

    Parameters
    ----------
    u : array_like, shape (n,)
        Inputs applied (physical, after the plant's clipping).
    y : array_like, shape (n + 1,)
        Outputs ``y[0 .. n]`` (physical): ``y[k + 1]`` follows ``u[k]``.
    na, nb, degrees : sequence of int
        Candidate output and input orders (``>= 1``) and polynomial degrees (1..3).
    max_delay : int
        Largest dead time ``nk >= 1`` tried.
    validation : float
        Held-out fraction at the end, in ``(0, 1)``; default 0.3.
    horizon : int
        Ticks ``>= 1`` of each simulation window of the score; default 30 (a predictive
        controller's horizon).
    ridge : float
        Ridge ``>= 0`` on the scaled coefficients; default 1e-12.
    u_min, u_max, scaling, dt, name
        Given to the model (:class:`NARXModel`).

    Returns
    -------
    Identification

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> u = excitation("babble", 300, rng)
    >>> y = np.zeros(301)
    >>> for k in range(300):
    ...     y[k + 1] = 0.7 * y[k] + 0.2 * np.tanh(u[k])
    >>> identify(u, y, na=(1,), nb=(1,)).model.orders[3] > 1
    True
    """
    u, y = np.asarray(u, float).ravel(), np.asarray(y, float).ravel()
    if y.size != u.size + 1:
        raise ValueError(f"y has {y.size} values and u {u.size}: need len(y) = len(u) + 1")
    if not (np.isfinite(u).all() and np.isfinite(y).all()):
        raise ValueError("u and y must be finite")
    validation = check_real("validation", validation, low=0.0, high=1.0, low_open=True,
                            high_open=True)
    max_delay = check_int("max_delay", max_delay, low=1)
    horizon = check_int("horizon", horizon, low=1)
    ridge = check_real("ridge", ridge, low=0.0)
    split = int(round(len(u) * (1 - validation)))
    longest = max(max(na), max_delay + max(nb))
    if split < 4 * longest or len(u) - split < 10:
        raise ValueError(f"an experiment of {len(u)} ticks is too short for max_delay="
                         f"{max_delay} (need about {4 * longest / (1 - validation):.0f})")
    centre = np.array([np.mean(y), np.mean(u)])
    spread = np.array([np.std(y) or 1.0, np.std(u) or 1.0])
    kw = {"u_min": u_min, "u_max": u_max, "scaling": scaling, "dt": dt, "name": name}
    train_y, train_u = y[: split + 1], u[:split]

    def score(orders):
        try:
            model = _fit(train_y, train_u, orders, centre, spread, ridge, **kw)
        except np.linalg.LinAlgError:
            return math.inf
        return _score(model, y, u, split, horizon)

    def one_step(orders):
        try:
            model = _fit(train_y, train_u, orders, centre, spread, ridge, **kw)
        except np.linalg.LinAlgError:
            return math.inf
        M, target, _ = _design(y, u, orders, centre, spread)
        held = M[-(len(u) - split):]
        return float(np.sqrt(np.mean((held @ model.theta - target[-len(held):]) ** 2)))

    delays = [(one_step((2, 2, nk, max(degrees))), nk) for nk in range(1, max_delay + 1)]
    best_nk = min(delays)[1]
    nks = sorted({max(1, best_nk - 1), best_nk, min(max_delay, best_nk + 1)})
    scores = [(orders, score(orders)) for orders in itertools.product(na, nb, nks, degrees)]
    best = min(s for _, s in scores)
    if not math.isfinite(best):
        raise ValueError("no candidate model simulates the held-out data without diverging")
    good = [(len(_monomials(o[0] + o[1], o[3])), abs(o[2] - best_nk), o, s) for o, s in scores
            if s <= 1.05 * best + 1e-6]
    _, _, orders, err = min(good)
    model = _fit(y, u, orders, centre, spread, ridge, **kw)
    return Identification(model=model, fit_error=err, scores=tuple(scores))


__all__ = ["EXCITATIONS", "Identification", "NARXModel", "UnitScaling", "excitation",
           "identify"]
