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

The paper's readings 3 and 6 (docs/readings.rst), each an option of :func:`rls_step`:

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
...     _ = rls_step(P, W, np.array(x), np.array(y), mu=0.0, lam=1.0, work=ws)
>>> np.round(W, 2)
array([[0.98, 1.96]])
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
from scipy.linalg import blas, lapack

from .validation import check_choice, check_real

REGULARIZERS = ("first-order", "safe", "exact")


def _fast_ok(mu, lam, regularizer) -> bool:
    # The per-tick test of the step's parameters: three comparisons (anything that cannot
    # be compared is refused by check_step's messages).
    try:
        return 0.0 <= mu < math.inf and 0.0 < lam <= 1.0 and regularizer in REGULARIZERS
    except TypeError:
        return False


def check_step(mu, lam, regularizer: str = "first-order") -> None:
    """Raise a ``ValueError`` naming the parameter when ``mu`` is not a finite real ``>= 0``,
    ``lam`` not in ``(0, 1]`` or ``regularizer`` not one of :data:`REGULARIZERS` (the checks
    of :func:`gain` and :func:`rls_step`).

    Examples
    --------
    >>> check_step(1e-6, 2.0)
    Traceback (most recent call last):
    ...
    ValueError: lam=2.0 is out of range: allowed (0.0, 1.0]
    """
    check_real("mu", mu, low=0.0)
    check_real("lam", lam, low=0.0, high=1.0, low_open=True)
    check_choice("regularizer", regularizer, REGULARIZERS)


class NumericalFault(ArithmeticError):
    """An RLS step would write non-finite or indefinite values; nothing was written."""


class RLSWorkspace:
    """Scratch buffers for :func:`rls_step`, allocated once so the hot loop allocates nothing
    (the :class:`Gain` that :func:`gain` returns included)."""

    def __init__(self, n: int):
        self.square = np.empty((n, n))
        self.g = np.empty(n)
        self.pg = np.empty(n)
        self.gain = Gain(self.g, math.nan, "none")
        self._factor_buffers: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def factor_buffers(self) -> tuple[np.ndarray, np.ndarray]:
        """Two more ``n x n`` buffers for the exact form of line 1 (made at its first use)."""
        if self._factor_buffers is None:
            n = self.g.size
            self._factor_buffers = (np.empty((n, n)), np.empty((n, n)))
        return self._factor_buffers


class Gain:
    """Line 3's gain ``k = g / denom`` (``g = P1 y``), the form of line 1 it was made with, and
    for the exact form the Cholesky factor of ``I + mu P`` (shared with line 1); unpacks as
    ``g, denom, form, factor``."""

    __slots__ = ("g", "denom", "form", "factor")

    def __init__(self, g: np.ndarray, denom: float, form: str,
                 factor: np.ndarray | None = None):
        self.g, self.denom, self.form, self.factor = g, denom, form, factor

    def __iter__(self) -> Iterator:
        return iter((self.g, self.denom, self.form, self.factor))


def infinity_norm(P: np.ndarray, work: np.ndarray | None = None) -> float:
    """``max_i sum_j |P_ij|``, an upper bound of ``lambda_max(P)`` for symmetric ``P``."""
    if P.ndim != 2:
        raise ValueError(f"P has shape {P.shape}: infinity_norm takes a matrix")
    return float(np.abs(P, out=work).sum(axis=1).max())


def cholesky_of_regularizer(P: np.ndarray, mu: float,
                            out: np.ndarray | None = None) -> np.ndarray:
    """The upper triangular Cholesky factor ``U`` of ``I + mu P`` (``U'U = I + mu P``, LAPACK
    ``potrf``), for the exact form of line 1 (formed in ``out``, ``n x n``, if given).

    ``I + mu P`` is symmetric, so its C-ordered array is factorised in place as the Fortran
    view (no copy).
    """
    a = np.multiply(P, mu, out=out)
    a.flat[:: P.shape[0] + 1] += 1.0
    c, info = lapack.dpotrf(a.T, lower=False, clean=True, overwrite_a=True)
    if info != 0:
        raise NumericalFault(f"I + mu P is not positive definite (LAPACK potrf info={info})")
    return c


def _exact(factor: np.ndarray, rhs: np.ndarray, out: np.ndarray | None = None,
           scratch: np.ndarray | None = None) -> np.ndarray:
    """``(I + mu P)^-1 rhs`` from the factor ``U`` of :func:`cholesky_of_regularizer`.

    A vector: two triangular solves (``potrs``).  A matrix: ``U^-1 (U^-T rhs)`` with the
    inverted triangle (``trtri``, in place of ``factor``, which it consumes) and two GEMMs,
    into ``out`` if given (``scratch``: an ``n x n`` buffer for the inner product); at
    ``n = 100`` that takes 3/4 of the time of OpenBLAS's triangular solves with ``n``
    right-hand sides, with the same accuracy (measured up to ``cond(I + mu P) = 1e6``).
    """
    if rhs.ndim == 1:
        x, info = lapack.dpotrs(factor, rhs, lower=False)
    else:
        inv, info = lapack.dtrtri(factor, lower=False, overwrite_c=True)
        x = None if info else np.dot(inv, np.dot(inv.T, rhs, out=scratch), out=out)
    if info != 0:
        raise NumericalFault(f"LAPACK potrs/trtri failed (info={info})")
    return x


def line1_form(P: np.ndarray, mu: float, regularizer: str,
               work: np.ndarray | None = None) -> str:
    """Which form of line 1 applies to this ``P``: ``"none"``, ``"first-order"`` or ``"exact"``.

    For ``"safe"``: first-order when ``mu`` times an upper bound of ``lambda_max(P)`` is at most
    1/2 (the trace, O(n), then the infinity norm, O(n^2)), exact otherwise.
    """
    if mu == 0.0:
        return "none"
    if regularizer != "safe":
        return regularizer
    if mu * P.trace() <= 0.5 or mu * infinity_norm(P, work) <= 0.5:
        return "first-order"
    return "exact"


def gain(P: np.ndarray, y: np.ndarray, mu: float, lam: float, regularizer: str = "first-order",
         work: RLSWorkspace | None = None) -> Gain:
    """Line 3's gain ``k = P_new y = g / denom``, with ``g = P1 y`` and ``denom = lambda +
    y' P1 y``, formed from the ``P`` before line 1 without forming ``P1`` (O(n^2); for the
    exact form one Cholesky solve).  Pure: ``P`` is not modified.

    With ``work``, ``g`` and the :class:`Gain` itself are the workspace's (overwritten by its
    next gain).  ``mu``, ``lam`` and ``regularizer`` as for :func:`rls_step`
    (:func:`check_step`).
    """
    if not _fast_ok(mu, lam, regularizer):
        check_step(mu, lam, regularizer)
    form = "none" if mu == 0.0 else line1_form(P, mu, regularizer,
                                               None if work is None else work.square)
    # ndarray.dot is np.dot without its dispatch layer (both PyArray_MatrixProduct2)
    g = P.dot(y, None if work is None else work.g)
    factor = None
    if form == "exact":
        factor = cholesky_of_regularizer(P, mu, None if work is None else
                                         work.factor_buffers[0])
        g[:] = _exact(factor, g)
    elif form == "first-order":
        # A P near overflow makes g non-finite here, and so denom (y is finite): rls_step
        # raises NumericalFault on it, so numpy's warning would only repeat the fault.  (Only
        # on this branch, a tick in regularize_every: errstate costs about 2 us a call.)
        with np.errstate(over="ignore", invalid="ignore"):
            g -= mu * P.dot(g, None if work is None else work.pg)
    denom = lam + float(y.dot(g))
    if work is None:
        return Gain(g, denom, form, factor)
    k = work.gain  # the workspace's: no object made a tick
    k.g, k.denom, k.form, k.factor = g, denom, form, factor
    return k


def rls_step(P: np.ndarray, W: np.ndarray, x: np.ndarray, y: np.ndarray, *, mu: float,
             lam: float, regularizer: str = "first-order", symmetrize: bool = True,
             work: RLSWorkspace | None = None, precomputed: Gain | None = None,
             reset_to: float | None = None, trace_max: float = math.inf,
             error: np.ndarray | None = None, new_weights: np.ndarray | None = None) -> bool:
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
        Replace ``P`` by ``(P + P') / 2`` after the step (the paper's reading 3,
        docs/readings.rst).
    work : RLSWorkspace, optional
        Scratch buffers, to allocate nothing.
    precomputed : Gain, optional
        :func:`gain` of this very ``(P, y, mu, lam, regularizer)``, when the caller has it.
    reset_to : float, optional
        Covariance resetting (a classic of adaptive control: Goodwin and Sin, 1984): when ``P``
        is found indefinite along ``y`` (``y' P1 y < 0``, impossible in exact arithmetic; it
        happens in float64 when ``P``'s condition number reaches ~1e8, e.g. when a saturated
        reservoir stops exciting most directions while a tiny ``mu`` lets ``P`` grow toward
        ``(1 - lambda) / mu``), restart from ``P = reset_to I`` instead of raising.
    trace_max : float
        ``> 0``: a ``P`` whose trace exceeds it after the step is scaled down to it
        (bounded-gain RLS); ``inf`` (default): off.
    error : ndarray, optional
        ``x - W y``, when the caller has it (the same operation, so the same bits).
    new_weights : ndarray, optional
        Line 3's ``W`` of this very step (:func:`update_weights` of ``W``, ``error`` and
        ``precomputed``), when the caller formed it: copied into ``W`` instead of recomputed.
        Ignored when ``P`` is reset (``reset_to``), which changes the gain.

    Returns
    -------
    bool
        True when ``P`` was reset at this step.

    Raises
    ------
    NumericalFault
        When the step would write non-finite values or ``P`` is not positive definite along
        ``y``; ``P`` and ``W`` are then left unchanged.
    ValueError
        For ``mu``, ``lam`` or ``regularizer`` outside their ranges (:func:`check_step`).
    """
    if not _fast_ok(mu, lam, regularizer):
        check_step(mu, lam, regularizer)
    if work is None:
        work = RLSWorkspace(P.shape[0])
    k = precomputed or gain(P, y, mu, lam, regularizer, work)
    g, denom, form, factor = k.g, k.denom, k.form, k.factor
    was_reset = reset_to is not None and not (denom >= lam and math.isfinite(denom))
    if was_reset:
        P[...] = 0.0
        P.flat[:: P.shape[0] + 1] = reset_to
        k = gain(P, y, mu, lam, regularizer, work)
        g, denom, form, factor = k.g, k.denom, k.form, k.factor
    if was_reset:
        new_weights = None
    err = x - W.dot(y) if error is None else error
    # A non-finite entry of g makes denom = lambda + y'g non-finite (y is finite); a NaN
    # fails both comparisons.
    if not 0.0 < denom < math.inf:
        raise NumericalFault(f"RLS denominator lambda + y'Py = {denom!r} (must be finite > 0)")
    entries = err if type(err) is np.ndarray and err.ndim == 1 else np.ravel(err)
    if not all(map(math.isfinite, entries.tolist())):
        raise NumericalFault(f"RLS prediction error is not finite: {err!r}")
    # Lines 1-2, checked before they replace P.  The factors 1/lambda (line 2) and 1/2
    # (symmetrisation, P = (S + S') / 2) are folded into the BLAS calls.  Only line 1 can break
    # P's exact symmetry (GEMM and the Cholesky solve round (i, j) and (j, i) differently); the
    # downdate written as -h h' with h = sqrt(scale / denom) g keeps it, since h_i h_j ==
    # h_j h_i in IEEE arithmetic, so a tick without line 1 needs no pass.
    symmetrize = symmetrize and form != "none"
    scale = (1.0 / lam) * (0.5 if symmetrize else 1.0)
    h = np.multiply(g, math.sqrt(scale / denom), out=work.pg)
    if form == "none" and scale * P.trace() < 1e300:
        # No line 1: P <- scale P - h h' in place, one GEMM of inner dimension 1 (P.T: the
        # Fortran view).  P is positive semi-definite with a finite trace far from overflow and
        # h is finite (denom was checked), so the result is finite.
        blas.dgemm(-1.0, h[:, None], h[None, :], beta=scale, c=P.T, overwrite_c=True)
    else:
        sq = work.square
        if form == "first-order":  # S = scale (P - mu P P), one fused GEMM
            sq[...] = P
            blas.dgemm(-mu * scale, P.T, P.T, beta=scale, c=sq.T, overwrite_c=True)
        elif form == "exact":  # S = scale (I + mu P)^-1 P
            np.multiply(_exact(factor, P, out=sq, scratch=work.factor_buffers[1]), scale,
                        out=sq)
        else:
            np.multiply(P, scale, out=sq)
        # Line 2: rank-one downdate in place (dger on the transposed view keeps C order).
        blas.dger(-1.0, h, h, a=sq.T, overwrite_a=True)
        # For a positive semi-definite matrix |P_ij| <= sqrt(P_ii P_jj): a finite trace
        # suffices.
        if not math.isfinite(sq.trace()):
            raise NumericalFault("RLS inverse correlation matrix would become non-finite")
        if symmetrize:
            np.add(sq, sq.T, out=P)
        else:
            P[...] = sq
    # Bounded gain: P <- P trace_max / trace(P) where trace(P) > trace_max (O(n) to test;
    # not even that for the unbounded steps, trace_max = inf: the perception's and the future
    # read-out's).
    if trace_max != math.inf:
        t = P.trace()
        if t > trace_max:
            P *= trace_max / t
    # Line 3 in place, or the caller's new_weights of this very step copied (unless they are
    # W itself).
    if new_weights is None:
        update_weights(W, err, g, denom)
    elif new_weights is not W:
        W[...] = new_weights
    return was_reset


def update_weights(W: np.ndarray, err, g: np.ndarray, denom: float) -> None:
    """Line 3 of Algorithm 1, ``W <- W + err k'`` with ``k = P_new y = g / denom`` (the
    ``1 / denom`` folded into the update), in place.

    Examples
    --------
    >>> import numpy as np
    >>> W = np.zeros((1, 2))
    >>> update_weights(W, np.array([2.0]), np.array([1.0, 0.0]), 2.0)
    >>> W
    array([[1., 0.]])
    """
    if W.ndim == 1:
        W += (float(err) / denom) * g
    else:
        blas.dger(1.0 / denom, g, err, a=W.T, overwrite_a=True)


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
    if not 0.0 <= rate < math.inf:  # one comparison a tick (a NaN fails it)
        check_real("rate", rate, low=0.0)
        raise ValueError(f"rate={rate!r} must be a finite real >= 0")
    W += rate * np.multiply.outer(np.atleast_1d(err), y).reshape(W.shape)
