"""Regularised recursive least squares (paper, Algorithm 1) and the LMS rule (equation LMS algo).

The problem solved recursively, for weights ``W`` (``m x n``), targets ``x_s`` (``m``) and
observations ``y_s`` (``n``)::

    minimise  H_t = sum_s lambda^(t - s) ||x_s - W y_s||^2 + mu ||W||^2

Algorithm 1, one step (``P`` is the ``n x n`` inverse correlation matrix of the observations)::

    1. P <- P - mu P^2                                   non-fading regularisation
    2. P <- (P - P y y' P / (lambda + y' P y)) / lambda   forgetting and rank-one update
    3. W <- W + (x - W y) (P y)'                         with the P of line 2

Line 3 uses the updated ``P``, so ``P y = g / (lambda + y' g)`` with ``g`` the vector ``P y`` of
line 1's ``P``: the gain costs ``O(n^2)`` and can be formed before the ``O(n^3)`` line 1 is
carried out (:func:`gain`), which is what a python-control output function needs.

Readings (PAPER-NOTES.md items 3 and 6), each an option of :func:`rls_step`:

``regularizer``
    ``"first-order"``: line 1 as printed; ``P - mu P^2`` is positive definite only while
    ``mu lambda_max(P) < 1`` (as printed, ``mu eta > 1`` makes ``P`` negative definite in one
    step, and with forgetting ``P`` grows toward ``(1 - lambda) / mu`` where the margin is
    thin).  ``"exact"``: ``P <- (P^-1 + mu I)^-1``, of which line 1 is the first-order
    expansion; always positive definite, never above ``1 / mu``.  ``"safe"``: line 1 while
    ``mu ||P||_inf <= 1/2`` (then ``mu lambda_max(P) <= 1/2`` and line 1 is positive definite
    and close to the exact form), the exact form otherwise.  Capping ``mu`` at
    ``0.5 / ||P||_F`` instead was measured here and fails: where several eigenvalues of ``P``
    are large, the cap weakens the regulariser and ``P`` grows by ``1 / lambda`` a tick until it
    loses definiteness in float64.  Algorithm 1 as printed also omits a ``-lambda mu P W``
    term, so it is not the exact minimiser of ``H_t``; we keep it as printed in every reading.
``symmetrize``
    In plain float64 the antisymmetric part of ``P`` grows about 1.05x per step with
    ``lambda = 0.9`` and every run blows up; replacing ``P`` by ``(P + P') / 2`` after each step
    changes nothing in exact arithmetic and removes the blow-up.

With ``mu = 0`` and ``P_0 = eta I`` the weights equal the exponentially weighted ridge solution
``W_t = (sum lambda^(t-s) x_s y_s' + lambda^(t+1) W_0 / eta)(sum lambda^(t-s) y_s y_s'
+ lambda^(t+1) I / eta)^-1`` at every step (tested).

Examples
--------
>>> import numpy as np
>>> from ideomotor_ctrl.rls import RLSWorkspace, rls_step
>>> P, W = np.eye(2), np.zeros((1, 2))
>>> ws = RLSWorkspace(2)
>>> for x, y in [([1.0], [1.0, 0.0]), ([2.0], [0.0, 1.0])] * 50:
...     rls_step(P, W, np.array(x), np.array(y), mu=0.0, lam=1.0, work=ws)
>>> np.round(W, 2)
array([[0.98, 1.96]])
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import blas, lapack

REGULARIZERS = ("first-order", "safe", "exact")


class NumericalFault(ArithmeticError):
    """An RLS step would write non-finite or indefinite values; nothing was written."""


class RLSWorkspace:
    """Scratch buffers for :func:`rls_step`, allocated once so the hot loop allocates nothing."""

    def __init__(self, n: int):
        self.square = np.empty((n, n))
        self.g = np.empty(n)
        self.pg = np.empty(n)


def infinity_norm(P: np.ndarray) -> float:
    """``max_i sum_j |P_ij|``, an upper bound of ``lambda_max(P)`` for symmetric ``P``."""
    return float(np.abs(P).sum(axis=1).max())


def _exact(P: np.ndarray, mu: float, rhs: np.ndarray) -> np.ndarray:
    """``(I + mu P)^-1 rhs`` by Cholesky (LAPACK ``posv``); ``P`` symmetric positive definite."""
    a = P * mu
    a.flat[:: P.shape[0] + 1] += 1.0
    _, x, info = lapack.dposv(a, rhs)
    if info != 0:
        raise NumericalFault(f"I + mu P is not positive definite (LAPACK posv info={info})")
    return x


def line1_form(P: np.ndarray, mu: float, regularizer: str) -> str:
    """Which form of line 1 applies to this ``P``: ``"none"``, ``"first-order"`` or ``"exact"``."""
    if mu == 0.0:
        return "none"
    if regularizer == "safe":
        return "first-order" if mu * infinity_norm(P) <= 0.5 else "exact"
    return regularizer


def regularized_times(P: np.ndarray, y: np.ndarray, mu: float, regularizer: str,
                      out: np.ndarray | None = None, work: np.ndarray | None = None) -> np.ndarray:
    """``P1 y`` where ``P1`` is line 1's regularised ``P``, without forming ``P1`` (O(n^2)).

    For ``"exact"`` this solves ``(I + mu P) z = P y`` (O(n^3)).
    """
    g = np.dot(P, y, out=out)
    form = line1_form(P, mu, regularizer)
    if form == "none":
        return g
    if form == "exact":
        g[:] = _exact(P, mu, g)
        return g
    pg = np.dot(P, g, out=work)
    g -= mu * pg
    return g


def gain(P: np.ndarray, y: np.ndarray, mu: float, lam: float, regularizer: str = "first-order",
         work: RLSWorkspace | None = None) -> tuple[np.ndarray, float]:
    """Line 3's gain ``k = P_new y`` and line 2's denominator ``lambda + y' P1 y``.

    ``P`` is the matrix before line 1.  Returns ``(g, denom)`` with ``k = g / denom``; ``g`` is
    ``P1 y`` (a workspace buffer when ``work`` is given).  Pure: ``P`` is not modified.
    """
    g = regularized_times(P, y, mu, regularizer,
                          out=None if work is None else work.g,
                          work=None if work is None else work.pg)
    denom = lam + float(np.dot(y, g))
    return g, denom


def rls_step(P: np.ndarray, W: np.ndarray, x: np.ndarray, y: np.ndarray, *, mu: float,
             lam: float, regularizer: str = "first-order", symmetrize: bool = True,
             work: RLSWorkspace | None = None) -> None:
    """One regularised RLS step (Algorithm 1), in place on ``P`` (``n x n``) and ``W``
    (``m x n``, or ``n`` for one output).

    Parameters
    ----------
    P, W : ndarray
        Inverse correlation matrix and weights, updated in place.
    x : ndarray
        Target (``m``, or a scalar for one output).
    y : ndarray
        Observation (``n``).
    mu : float
        Non-fading regularisation, ``mu >= 0``.
    lam : float
        Forgetting factor in ``(0, 1]``.
    regularizer : {"first-order", "safe", "exact"}
        How line 1 is carried out (module docstring).
    symmetrize : bool
        Replace ``P`` by ``(P + P') / 2`` after the step (PAPER-NOTES item 3).
    work : RLSWorkspace, optional
        Scratch buffers, to allocate nothing.

    Raises
    ------
    NumericalFault
        When the step would write non-finite values or ``P`` is not positive definite along
        ``y``; ``P`` and ``W`` are then left unchanged.
    """
    if work is None:
        work = RLSWorkspace(P.shape[0])
    g, denom = gain(P, y, mu, lam, regularizer, work)
    err = x - np.dot(W, y)
    if not (denom > 0.0 and np.isfinite(denom)) or not np.isfinite(g).all():
        raise NumericalFault(f"RLS denominator lambda + y'Py = {denom!r} (must be finite > 0)")
    if not np.all(np.isfinite(err)):
        raise NumericalFault(f"RLS prediction error is not finite: {err!r}")
    # Line 1 into the scratch matrix, checked before it replaces P.
    sq = work.square
    form = line1_form(P, mu, regularizer)
    if form == "none":
        sq[...] = P
    elif form == "exact":
        sq[...] = _exact(P, mu, P)
    else:
        np.dot(P, P, out=sq)
        sq *= -mu
        sq += P
    # Line 2: rank-one downdate in place (dger on the transposed view keeps C order intact).
    blas.dger(-1.0 / denom, g, g, a=sq.T, overwrite_a=True)
    sq *= 1.0 / lam
    if not np.isfinite(sq.sum()):
        raise NumericalFault("RLS inverse correlation matrix would become non-finite")
    if symmetrize:
        np.add(sq, sq.T, out=P)
        P *= 0.5
    else:
        P[...] = sq
    # Line 3 with k = P_new y = g / denom.
    k = g
    k *= 1.0 / denom
    if W.ndim == 1:
        W += float(err) * k
    else:
        blas.dger(1.0, k, err, a=W.T, overwrite_a=True)


def lms_step(W: np.ndarray, x: np.ndarray, y: np.ndarray, rate: float) -> None:
    """The paper's LMS rule (equation LMS algo, perceptive line): ``W <- W + rate (x - W y) y'``.

    In place.  The motor line of that equation, ``W_a <- W_a + eps_a W_p| v_r[t] v_r[t-1]'``,
    is this rule with target ``W_a v_r[t-1] + W_p| v_r[t]``, observation ``v_r[t-1]``.

    Examples
    --------
    >>> import numpy as np
    >>> W = np.zeros((1, 2))
    >>> lms_step(W, np.array([1.0]), np.array([1.0, 0.0]), rate=0.5)
    >>> W
    array([[0.5, 0. ]])
    """
    err = x - np.dot(W, y)
    if not np.all(np.isfinite(err)):
        raise NumericalFault(f"LMS prediction error is not finite: {err!r}")
    W += rate * np.multiply.outer(np.atleast_1d(err), y).reshape(W.shape)
