"""One implementation of each step of the paper's Algorithms 2 and 3.

Algorithm 2, Algorithm 3 and the dead-time form all call these functions; the line numbers
are Algorithm 2's, Algorithm 3's in brackets.  Equation (1) itself is
:meth:`~ideomotor_ctrl.reservoir.Reservoir.step` (through a sequence of inputs,
:meth:`~ideomotor_ctrl.reservoir.Reservoir.roll`), and Algorithm 1 (one RLS step)
:func:`~ideomotor_ctrl.rls.rls_step`.

==============================  ==============================================
paper                           function
==============================  ==============================================
line 8 [8]  motor target        :func:`motor_target` (:func:`motor_gain`, :func:`free_prediction`)
line 9 [9]  motor RLS           :func:`motor_gain_of_rls`, :func:`learned_motor_weights`
line 11 [11] reservoir          :func:`reservoir_with_action`
line 13 [14-15] perception RLS  :func:`learn_readout`
line 15 [17] perception         :func:`perception`
[18] future                     :func:`future`
line 16 [19] action             :func:`action`
LMS algo (lines 9, 13 [9, 14-15]) :func:`learn_readout_lms` (:func:`lms_rate`)
fully connected (lines 9, 16)   :func:`motor_observation`, :func:`add_perception_action`
reference trajectory (line 8)   :func:`reference_trajectory` (not in the paper)
Algorithm 3's innovation [8]    :func:`horizon_error`, :func:`oldest_slot` (not in the paper)
==============================  ==============================================

The dead-time form's roll through the dead time (not in the paper) is
:func:`~.dead_time.roll_through_dead_time`.

Examples
--------
>>> import numpy as np
>>> perception(np.array([1.0]), np.array([3.0]), alpha=0.5, out=np.empty(1))
array([2.])
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ... import rls
from ...reservoir import Reservoir

# Products are ndarray.dot: np.dot without its dispatch layer, the same C function
# (PyArray_MatrixProduct2), so the same kernel and bits.


def motor_gain(readout: np.ndarray, W_ra: np.ndarray,
               out: np.ndarray | None = None) -> np.ndarray:
    """``M = W W_ra`` (``q x n_a``): the action's effect on the prediction ``W v_r`` per
    ``tau``, with ``W`` the controlled rows of ``W_pr`` [``W_fr``] (the derivation after
    equation 4); into ``out`` if given.

    Examples
    --------
    >>> import numpy as np
    >>> motor_gain(np.ones((1, 2)), np.ones((2, 1)))
    array([[2.]])
    """
    return readout.dot(W_ra, out)


def pseudo_inverse(M: np.ndarray, damping: float = 0.0) -> np.ndarray:
    """``M^+`` of the ``q x n_a`` motor gain: the Moore-Penrose pseudo-inverse (``m / m^2``
    for one action and one output, 0 for ``m = 0``) or, with ``damping = d > 0``, the damped
    least-squares inverse ``M' (M M' + delta^2 I)^-1`` with ``delta = d s_max`` (``s_max``
    the largest singular value of ``M``; Nakamura and Hanafusa 1986, Wampler 1986).

    Through the singular values ``s_i`` of ``M`` the damped inverse is ``s_i / (s_i^2 +
    delta^2)``: at most ``1 / (2 delta)`` for every ``s_i``, so a singular or nearly singular
    ``M`` gives a bounded motor target, while ``s_i >> delta`` keeps ``1 / s_i`` (the relative
    error ``delta^2 / (s_i^2 + delta^2)``).  A zero ``M`` gives 0.

    Examples
    --------
    >>> import numpy as np
    >>> pseudo_inverse(np.array([[4.0]]))
    array([[0.25]])
    >>> pseudo_inverse(np.array([[1.0, 0.0], [0.0, 1e-12]]), damping=0.01).round(6)
    array([[0.9999, 0.    ],
           [0.    , 0.    ]])
    """
    if M.size == 1:
        m = float(M[0, 0])
        d = m * m
        if damping:
            d += (damping * m) ** 2
        return np.array([[m / d if d > 0.0 else 0.0]])
    if not damping:
        return np.linalg.pinv(M)
    U, s, Vt = np.linalg.svd(M, full_matrices=False)
    delta = damping * s[0] if s.size else 0.0
    denom = s * s + delta * delta
    inv = np.divide(s, denom, out=np.zeros_like(s), where=denom > 0.0)
    return (Vt.T * inv) @ U.T


def free_prediction(readout: np.ndarray, reservoir: Reservoir, v_r: np.ndarray,
                    drive: np.ndarray, out: np.ndarray | None = None,
                    into: np.ndarray | None = None, W_fp: np.ndarray | None = None,
                    v_p: np.ndarray | None = None) -> np.ndarray:
    """``W ((1 - l tau) v_r + tau drive)``: line 8's prediction of the next output without the
    action's part, ``drive = W_rr s(v_r) + W_rp v_p`` (``out``: a scratch buffer of ``n_r``,
    ``into``: one for the prediction); with ``W_fp``, the :func:`future` read-out of that
    reservoir and of ``v_p``, the perception that drives it.

    Examples
    --------
    >>> import numpy as np
    >>> res = Reservoir(np.zeros((1, 1)), np.eye(1), tau=0.5, bias=0.0)
    >>> free_prediction(np.ones((1, 1)), res, np.ones(1), np.ones(1))
    array([1.])
    >>> free_prediction(np.ones((1, 1)), res, np.ones(1), np.ones(1), W_fp=np.ones((1, 1)),
    ...                 v_p=np.array([2.0]))
    array([3.])
    """
    return future(readout, reservoir.advance(v_r, drive, out=out), W_fp, v_p, out=into)


def reference_trajectory(r: np.ndarray, y: np.ndarray, pole: float,
                         horizon: int) -> np.ndarray:
    """``r - a^h (r - y)``: where a reference trajectory of pole ``a`` per tick from the output
    ``y[k]`` towards ``r`` stands ``h = horizon`` ticks ahead, the output line 8 aims at in
    place of ``r`` (not in the paper: the reference trajectory of predictive control, as in
    EPSAC, De Keyser 2003; ``a = 0`` is ``r``).

    Examples
    --------
    >>> import numpy as np
    >>> reference_trajectory(np.array([1.0]), np.array([0.0]), 0.5, 2)
    array([0.75])
    """
    return r - pole ** horizon * (r - y)


def motor_target(M: np.ndarray, free: np.ndarray, r: np.ndarray, *, tau: float,
                 divide_by_tau: bool, innovation: float = 0.0,
                 error: np.ndarray | None = None, damping: float = 0.0) -> np.ndarray:
    """Line 8 [8]: ``y_m = M^+ (r - free) / tau``, unclipped, ``free`` the
    :func:`free_prediction`.

    ``divide_by_tau`` is the derivation after equation (4) (False: as printed, the paper's
    reading 2 in docs/readings.rst).  ``innovation = beta > 0`` aims at ``r - beta error``
    instead, ``error`` the perception's error on ``y[k]`` (:func:`prediction_error`).
    ``damping``: of :func:`pseudo_inverse`.

    Examples
    --------
    >>> import numpy as np
    >>> motor_target(np.array([[2.0]]), np.array([0.0]), np.array([1.0]), tau=0.5,
    ...              divide_by_tau=True)
    array([1.])
    """
    resid = r - free
    if innovation:
        if error is None:
            raise ValueError("motor_target: innovation > 0 needs the perception's error")
        resid -= innovation * error
    if divide_by_tau:
        resid /= tau
    return pseudo_inverse(M, damping).dot(resid)


def prediction_error(y_controlled: np.ndarray, free: np.ndarray, M: np.ndarray,
                     v_a: np.ndarray, *, tau: float) -> np.ndarray:
    """``y[k] - W v_r[k]``, ``v_r[k]`` line 11's reservoir with the previous action ``v_a``,
    as ``y[k] - (free + tau M v_a)`` (``free`` the :func:`free_prediction`): the innovation of
    line 8.

    Examples
    --------
    >>> import numpy as np
    >>> prediction_error(np.array([1.0]), np.array([0.0]), np.ones((1, 1)), np.array([1.0]),
    ...                  tau=0.5)
    array([0.5])
    """
    return y_controlled - (free + tau * M.dot(v_a))


#: ``eps`` of the normalised LMS step ``rate / (eps + |v|^2)`` (:func:`lms_rate`).
NLMS_EPS = 1e-6


def lms_rate(rate: float, v: np.ndarray, *, normalised: bool) -> float:
    """The LMS step on the observation ``v``: ``rate`` (the paper's ``eps_p``, ``eps_a`` of
    equation LMS algo) or, ``normalised``, ``rate / (eps + v'v)`` (normalised LMS, stable for
    ``0 < rate < 2``: Haykin, Adaptive Filter Theory, 2002, section 6.1).

    Examples
    --------
    >>> import numpy as np
    >>> lms_rate(0.5, np.array([1.0, 1.0]), normalised=True) == 0.5 / (NLMS_EPS + 2.0)
    True
    """
    return rate / (NLMS_EPS + float(np.dot(v, v))) if normalised else rate


def learn_readout_lms(W: np.ndarray, x: np.ndarray, v: np.ndarray, *, rate: float,
                      normalised: bool) -> None:
    """Lines 9 and 13 [9, 14, 15] under LMS, in place: the gradient step of the read-out's
    criterion (equation RLS pple, ``H^p`` or ``H^a``) towards the target ``x`` on the
    observation ``v``, ``W <- W + eps (x - W v) v'`` (:func:`~ideomotor_ctrl.rls.lms_step`,
    the perceptive line of equation LMS algo), ``eps`` by :func:`lms_rate`.  For line 9 ``x``
    is line 8's motor target: the gradient of equation (modified ideomotor principles).

    Examples
    --------
    >>> import numpy as np
    >>> W = np.zeros((1, 2))
    >>> learn_readout_lms(W, np.array([1.0]), np.array([1.0, 1.0]), rate=1.0, normalised=True)
    >>> np.round(W, 6)
    array([[0.5, 0.5]])
    """
    rls.lms_step(W, x, v, lms_rate(rate, v, normalised=normalised))


def motor_observation(v_r: np.ndarray, v_p: np.ndarray, out: np.ndarray,
                      goal: np.ndarray | None = None) -> np.ndarray:
    """Line 9 [9]'s observation in the fully connected variant, ``[v_r; v_p]`` (into ``out``,
    ``n_r + n_y``), with ``motor_from_goal`` ``[v_r; v_p; goal]``: what the previous action
    ``W_ar v_r + W_ap v_p (+ W_ag goal)`` was read from.

    Examples
    --------
    >>> import numpy as np
    >>> motor_observation(np.ones(2), np.zeros(1), np.empty(3))
    array([1., 1., 0.])
    >>> motor_observation(np.ones(2), np.zeros(1), np.empty(4), goal=np.array([5.0]))
    array([1., 1., 0., 5.])
    """
    n, m = v_r.size, v_r.size + v_p.size
    out[:n], out[n:m] = v_r, v_p
    if goal is not None:
        out[m:] = goal
    return out


def add_perception_action(u: np.ndarray, W_ap: np.ndarray, v_p: np.ndarray,
                          W_ag: np.ndarray | None = None,
                          goal: np.ndarray | None = None) -> np.ndarray:
    """Line 16 [19] in the fully connected variant: ``u <- u + W_ap v_p`` in place, ``u`` the
    action ``W_ar v_r`` (:func:`action`) and ``v_p`` line 15 [17]'s perception (with
    ``motor_from_goal``, ``W_ag`` given, then also ``u <- u + W_ag goal``, the goal shown).

    Examples
    --------
    >>> import numpy as np
    >>> add_perception_action(np.array([1.0]), np.array([[2.0]]), np.array([0.5]))
    array([2.])
    >>> add_perception_action(np.array([1.0]), np.array([[2.0]]), np.array([0.5]),
    ...                       np.array([[1.0]]), np.array([3.0]))
    array([5.])
    """
    u += W_ap.dot(v_p)
    if W_ag is not None:
        u += W_ag.dot(goal)
    return u


class MotorStatus(Enum):
    """What motor learning (lines 8-9) does on a tick."""

    OFF = "off"  #: not this tick (warm-up, frozen form)
    LEARN = "learn"  #: one RLS step towards the motor target
    RESET = "reset"  #: ``P_a`` lost definiteness: reset to ``eta I``, no step


@dataclass(slots=True)
class MotorStep:
    """Lines 8-9 of a tick, formed without touching ``P_a``: the status, the (clipped) motor
    target, the RLS gain, the motor weights after the step (``W_ar`` when not learning) and
    the error ``target - W_ar v_r`` they were learned from; under LMS or in the fully
    connected variant (:mod:`.variants`) also the observation learned on, the learned matrix
    of that observation (``W_ar``, ``[W_ar W_ap]`` or ``[W_ar W_ap W_ag]``) and ``W_ap``,
    ``W_ag`` (views of it)."""

    status: MotorStatus
    W_ar: np.ndarray
    target: np.ndarray | None = None
    gain: rls.Gain | None = None
    error: np.ndarray | None = None
    observation: np.ndarray | None = None
    weights: np.ndarray | None = None
    W_ap: np.ndarray | None = None
    W_ag: np.ndarray | None = None


def motor_gain_of_rls(P_a: np.ndarray, v_r: np.ndarray, *, mu: float, lam: float,
                      regularizer: str, work: rls.RLSWorkspace,
                      p_reset: bool) -> rls.Gain | None:
    """Line 9 [9]'s RLS gain on ``v_r`` (:func:`~ideomotor_ctrl.rls.gain`, pure); ``None``
    where ``P_a`` has lost definiteness and ``p_reset`` asks for a reset (else it raises
    :class:`~ideomotor_ctrl.rls.NumericalFault`).

    Examples
    --------
    >>> import numpy as np
    >>> k = motor_gain_of_rls(np.eye(2), np.ones(2), mu=0.0, lam=1.0, regularizer="safe",
    ...                       work=rls.RLSWorkspace(2), p_reset=True)
    >>> k.denom
    3.0
    """
    try:
        k = rls.gain(P_a, v_r, mu, lam, regularizer, work)
    except rls.NumericalFault:
        if not p_reset:
            raise
        return None
    if p_reset and not 0.0 < k.denom < math.inf:  # NaN fails both comparisons
        return None
    return k


def learned_motor_weights(W_ar: np.ndarray, target: np.ndarray, v_r: np.ndarray,
                          k: rls.Gain, out: np.ndarray | None = None,
                          error: np.ndarray | None = None,
                          product: np.ndarray | None = None) -> np.ndarray:
    """Line 9 [9]'s new ``W_ar`` (a copy, ``n_a x n_r``, into ``out`` if given): line 3 of
    Algorithm 1 with the gain ``k``, the same operation :func:`~ideomotor_ctrl.rls.rls_step`
    applies in place; ``error`` (``n_a``), if given, receives ``target - W_ar v_r``, and
    ``product`` (``n_a``) ``W_ar v_r``.

    Examples
    --------
    >>> import numpy as np
    >>> k = rls.gain(np.eye(2), np.ones(2), 0.0, 1.0)
    >>> learned_motor_weights(np.zeros((1, 2)), np.array([3.0]), np.ones(2), k)
    array([[1., 1.]])
    """
    if out is None:
        W = W_ar.copy()
    else:
        W = out
        W[...] = W_ar
    err = np.subtract(target, W_ar.dot(v_r, product), out=error)
    rls.update_weights(W, err, k.g, k.denom)
    return W


def reservoir_with_action(reservoir: Reservoir, v_r: np.ndarray, drive: np.ndarray,
                          W_ra: np.ndarray, v_a: np.ndarray,
                          out: np.ndarray | None = None) -> np.ndarray:
    """Line 11 [11]: ``v_r <- (1 - l tau) v_r + tau (drive + W_ra v_a)`` with the previous
    tick's action ``v_a`` (the paper's reading 5, docs/readings.rst); ``drive`` is updated in
    place to ``drive + W_ra v_a``.

    Examples
    --------
    >>> import numpy as np
    >>> res = Reservoir(np.zeros((1, 1)), np.ones((1, 2)), tau=0.5, bias=0.0)
    >>> reservoir_with_action(res, np.zeros(1), np.zeros(1), np.ones((1, 1)), np.ones(1))
    array([0.5])
    """
    np.add(drive, W_ra.dot(v_a), out=drive)
    return reservoir.advance(v_r, drive, out=out)


def learn_readout(P: np.ndarray, W: np.ndarray, x: np.ndarray, v: np.ndarray, *, mu: float,
                  lam: float, regularizer: str, symmetrize: bool, work: rls.RLSWorkspace,
                  eta: float, p_reset: bool, error: np.ndarray | None = None,
                  precomputed: rls.Gain | None = None,
                  new_weights: np.ndarray | None = None) -> bool:
    """Line 13 [14] (``W_pr`` to ``y[k]``) and [15] (``W_fr`` to ``y[k]`` from
    ``v_r[k - delay]``): one RLS step (Algorithm 1); with ``p_reset`` a step that would lose
    definiteness resets ``P <- eta I`` instead (``W`` kept).  ``error``: ``x - W v``, when the
    caller has it; ``precomputed``, ``new_weights``: this step's gain and weights, when the
    caller formed them (:func:`~ideomotor_ctrl.rls.rls_step`).  Returns True on a reset.

    Examples
    --------
    >>> import numpy as np
    >>> P, W = np.eye(2), np.zeros((1, 2))
    >>> learn_readout(P, W, np.array([2.0]), np.ones(2), mu=0.0, lam=1.0, regularizer="safe",
    ...               symmetrize=True, work=rls.RLSWorkspace(2), eta=1.0, p_reset=True)
    False
    """
    try:
        rls.rls_step(P, W, x, v, mu=mu, lam=lam, regularizer=regularizer,
                     symmetrize=symmetrize, work=work, error=error, precomputed=precomputed,
                     new_weights=new_weights)
    except rls.NumericalFault:
        if not p_reset:
            raise
        P[...] = 0.0
        np.fill_diagonal(P, eta)
        return True
    return False


def perception(prediction: np.ndarray, y: np.ndarray, *, alpha: float,
               out: np.ndarray) -> np.ndarray:
    """Line 15 [17]: ``v_p = (1 - alpha) W_pr v_r + alpha y`` from the prediction ``W_pr v_r``,
    into ``out`` (which may be ``prediction``).

    Examples
    --------
    >>> import numpy as np
    >>> perception(np.array([1.0]), np.array([0.0]), alpha=0.25, out=np.empty(1))
    array([0.75])
    """
    np.multiply(prediction, 1.0 - alpha, out=out)
    out += alpha * y
    return out


def future(W_fr: np.ndarray, v_r: np.ndarray, W_fp: np.ndarray | None = None,
           v_p: np.ndarray | None = None, out: np.ndarray | None = None) -> np.ndarray:
    """[18]: ``v_f = W_fr v_r``, the prediction of ``y[k + delay]`` (printed ``W_f v_f``, the
    paper's reading 11 in docs/readings.rst); with ``future_from_perception`` (``W_fp``
    given) ``v_f = W_fr v_r + W_fp v_p``, ``v_p`` the perception that drove ``v_r`` (into
    ``out`` if given).

    Examples
    --------
    >>> import numpy as np
    >>> future(np.ones((1, 2)), np.ones(2))
    array([2.])
    >>> future(np.ones((1, 2)), np.ones(2), np.full((1, 1), 3.0), np.array([0.5]))
    array([3.5])
    """
    v_f = W_fr.dot(v_r, out)
    if W_fp is not None:
        v_f += W_fp.dot(v_p)
    return v_f


def oldest_slot(tick: int, delay: int) -> int:
    """The row of Algorithm 3's history of ``delay + 1`` activities (written at row ``tick %
    (delay + 1)``) that holds the activity of tick ``tick - delay``, the observation [15]
    learns ``y[tick]`` on.

    Examples
    --------
    >>> oldest_slot(7, 3), 7 % 4
    (0, 3)
    """
    return (tick + 1) % (delay + 1)


def action_changes(history_u: np.ndarray, tick: int, out: np.ndarray) -> np.ndarray:
    """``u[t + j] - u[t - 1]`` for ``j`` in ``0 .. delay - 1``, ``t = tick - delay``: how the
    actions moved after the activity of ``delay`` ticks ago, which held ``u[t - 1]`` (the
    observation ``future_moves`` adds to [15], not in the paper: the future inputs of a
    multi-step predictor learned in closed loop, so that the read-out of the activity is the
    prediction with the action held).  ``history_u``: ``delay + 1`` rows, ``u[s]`` at row ``s
    % (delay + 1)``, holding ``u[tick - delay - 1] .. u[tick - 1]``; into ``out`` (``delay``
    rows).

    Examples
    --------
    >>> import numpy as np
    >>> history = np.array([[3.0], [1.0], [2.0]])  # delay 2 at tick 3: u[0], u[1], u[2]
    >>> action_changes(history, 3, np.empty((2, 1))).ravel().tolist()  # u[1] - u[0], u[2] - u[0]
    [-2.0, -1.0]
    """
    rows = history_u.shape[0]
    after = history_u.take((tick + 1 + np.arange(rows - 1)) % rows, axis=0)
    return np.subtract(after, history_u[tick % rows], out=out)


def horizon_error(y_controlled: np.ndarray, W_fr: np.ndarray, v_past: np.ndarray,
                  W_fp: np.ndarray | None = None,
                  v_p_past: np.ndarray | None = None) -> np.ndarray:
    """``y[k] - yhat[k]``, ``yhat[k]`` the :func:`future` read-out of the activity of
    ``delay`` ticks before (and of the perception that drove it): the error of the
    prediction line 8 of Algorithm 3 inverts, the innovation of ``future_innovation`` (not in
    the paper: the output disturbance of dynamic matrix control, Cutler and Ramaker 1980,
    read over the horizon).

    Examples
    --------
    >>> import numpy as np
    >>> horizon_error(np.array([1.0]), np.ones((1, 2)), np.array([0.25, 0.25]))
    array([0.5])
    """
    return y_controlled - future(W_fr, v_past, W_fp, v_p_past)


def action(W_ar: np.ndarray, v_r: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Line 16 [19]: ``v_a = W_ar v_r``, before the action limits.

    Examples
    --------
    >>> import numpy as np
    >>> action(np.ones((1, 2)), np.array([1.0, 2.0]))
    array([3.])
    """
    return W_ar.dot(v_r, out)
