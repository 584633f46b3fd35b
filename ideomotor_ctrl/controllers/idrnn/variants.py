"""The IDRNN's learning variants: LMS read-outs, the fully connected network, the future
read-out of the perception.

**LMS** (``learning="lms"`` or ``"nlms"``; the paper's discussion, equation LMS algo).  Each
read-out takes the gradient step of its criterion of equation (RLS pple) instead of the RLS
step of Algorithm 1, :func:`~.steps.learn_readout_lms`:

- line 13 [14]: ``W_pr <- W_pr + eps_p (y - W_pr v_r) v_r'``;
- [15]: ``W_fr <- W_fr + eps_p (y| - W_fr v_r[k - delta]) v_r[k - delta]'``;
- line 9: ``W_ar <- W_ar + eps_a (y_m - W_ar v_r) v_r'``, ``y_m`` line 8's motor target (the
  gradient of equation modified ideomotor principles; the paper prints the motor line for the
  reward form, ``z = 0``, whose target is ``W_ar v_r + W_p| v_r``).

The paper prints a fixed step (``"lms"``); ``"nlms"`` divides it by ``eps + |v|^2`` for the
observation ``v`` (normalised LMS).  No ``P`` matrix is kept.

**Fully connected** (``motor_from_perception=True``; the paper's conclusion: "connections from
perceptive to motor area").  The motor area also reads the perceptive area::

    v_a[t] = W_ar v_r[t] + W_ap v_p[t]  =  W_a x[t],   W_a = [W_ar W_ap],  x = [v_r; v_p]

with ``v_p[t]`` line 15's perception (so the action sees the stimuli ``y[t]`` directly, through
``alpha W_ap``).  With ``motor_from_goal`` the motor area also reads the goal ``r[t]`` it is
shown, ``v_a[t] = W_ar v_r[t] + W_ap v_p[t] + W_ag r[t]``, and line 9 learns on
``x = [v_r; v_p; r]``: a hindsight target then teaches the action for that goal, not only for
that activity.  Unravelling equation (1) one tick, as after equation (4), with this action::

    z_t - W v_r[t] = tau (y_t - W W_ra W_a x[t-1])

so line 8's target is unchanged, ``y_m = M^+ (z - (1 - l tau) W v_r - tau W W_rr s(v_r) - tau
W W_rp v_p) / tau``, and so is the motor gain ``M = W W_ra`` (``v_p`` reaches the reservoir
through the fixed ``W_rp`` only, and ``W_ap`` acts through the action, whose effect per ``tau``
is still ``W W_ra``).  Line 9 learns ``W_a`` on the stacked observation ``x = [v_r; v_p]``
(RLS with an ``(n_r + n_y)``-square ``P_a``, or LMS), and line 16 is ``v_a = W_ar v_r + W_ap
v_p``.  Because the action reads line 15's perception, which follows line 13's learning, a
tick's plan forms line 13's step too (:func:`plan_perception`) and the commit writes those
very weights, so :meth:`~.controller.IDRNN.output` and :meth:`~.controller.IDRNN.step` agree
bit for bit.  Not with a dead time (the perception paired with the rolled reservoir is not
defined).

**Future from perception** (``future_from_perception``, Algorithm 3's default while RLS
tracks; not in the paper).
The future read-out [18] also reads the perception, as the fully connected motor area does::

    v_f[t] = W_fr v_r[t] + W_fp v_p[t-1]  =  W_f x[t],   W_f = [W_fr W_fp],  x = [v_r; v_p]

with ``v_p[t-1]`` the perception that drove ``v_r[t]`` (line [11] reads it; line [17] then
forms ``v_p[t]``), so ``y`` reaches the prediction of ``y[t + delta]`` through ``W_fp`` and
not only through the reservoir's weak input ``W_rp``.  [15] learns ``W_f`` on the stacked
observation of ``delta`` ticks ago, ``x[t - delta]`` (the history keeps ``v_p`` too, and
``P_f`` is ``(n_r + n_y)``-square): exactly what [18] read then.  Line 8 predicts the future
read-out of the next reservoir, which line [11] drives with the perception held now, so its
free prediction is ``W_fr ((1 - l tau) v_r + tau drive) + W_fp v_p`` and the action still
enters through ``v_r`` alone: ``M = W_fr W_ra`` as before (:func:`~.steps.free_prediction`).

**Future moves** (``future_moves``, Algorithm 3, not in the paper; the default beyond the
short horizon).
[15] also reads the changes of the actions after the activity, ``du = [u[t] - u[t-1]; ...;
u[t+delta-1] - u[t-1]]`` (:func:`~.steps.action_changes`; ``v_r[t]`` holds ``u[t-1]``)::

    y[t + delta]  ~  W_fr v_r[t] + W_fu du[t] + offset

so that ``W_fr`` alone is the prediction with the action held: fit in closed loop without
``du``, the read-out learns that the loop brings the output back to the set point.  Line 8
adds the moves the reference drives and feeds back the output disturbance in holds; the
``offset``, the weight of a constant, takes a load's offset (:mod:`.move_plan`); [15] forgets
at ``lambda_p`` until :data:`~.move_plan.SHORT_MEMORY_TICKS` after the warm-up, then at
``lambda_f`` (:func:`~.move_plan.forgetting`).  :func:`learn_future` stacks ``[v_r; v_p; du;
1]``, the parts a configuration has.

Examples
--------
>>> import numpy as np
>>> from ideomotor_ctrl.controllers.idrnn import IDRNN
>>> ctrl = IDRNN(seed=0, learning="nlms", motor_from_perception=True, warmup=0)
>>> sorted(k for k in ctrl.state.layout if k.startswith(("W_", "P_")))
['W_ag', 'W_ap', 'W_ar', 'W_pr']
>>> bool(np.array_equal(ctrl.output([0.1], [0.2]), ctrl.step([0.1], [0.2])))
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ... import rls
from . import move_plan, steps
from .config import IDRNNConfig
from .steps import MotorStatus, MotorStep

if TYPE_CHECKING:
    from .controller import IDRNN


def needed(cfg: IDRNNConfig) -> bool:
    """Whether the resolved ``cfg`` runs a variant of this module (LMS or the fully connected
    network).

    Examples
    --------
    >>> needed(IDRNNConfig(dead_time=5).resolved()), needed(IDRNNConfig(learning="lms"))
    (False, True)
    """
    return cfg.learning != "rls" or bool(cfg.motor_from_perception)


def future_perception(ctrl: IDRNN) -> np.ndarray | None:
    """``W_fp`` of the future read-out [18] (of the weights a tick reads) with
    ``future_from_perception`` in Algorithm 3, else ``None``.

    Examples
    --------
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> future_perception(IDRNN(seed=0, delay=5, future_from_perception=True)).shape
    (1, 1)
    >>> future_perception(IDRNN(seed=0, future_from_perception=True)) is None
    True
    """
    return ctrl._weights.W_fp if ctrl.delay and ctrl.future_from_perception else None


def future_parts(cfg: IDRNNConfig) -> tuple[int, int, int, int]:
    """Where ``v_r``, ``v_p`` and ``du`` end in [15]'s stacked observation ``[v_r; v_p; du;
    1]``, and its size (the parts ``cfg`` has; ``du`` holds the moves and, with
    a ``scaled_weight`` above 0, the scaled ones; the constant of the output's offset comes with
    ``du``): ``P_f`` is that size square.

    Examples
    --------
    >>> future_parts(IDRNNConfig(n_r=4, delay=3, future_moves=True).resolved())  # v_p: 1
    (4, 5, 11, 12)
    >>> future_parts(IDRNNConfig(n_r=4, delay=20).resolved())  # future_moves, no v_p
    (4, 4, 44, 45)
    """
    n = cfg.n_r
    n_p = n + (cfg.n_y if cfg.delay and cfg.future_from_perception else 0)
    n_u = n_p + (move_plan.move_rows(cfg) * cfg.n_u if cfg.delay and cfg.future_moves
                 else 0)
    return n, n_p, n_u, n_u + (1 if n_u > n_p else 0)


class FutureBuffers:
    """Arrays [15] writes with ``future_from_perception`` or ``future_moves``, allocated once:
    the stacked observation ``[v_r; v_p; du; 1]`` (the parts the configuration has), the
    weights ``[W_fr W_fp W_fu offset]``, the actions' changes ``du`` and their RLS workspace."""

    def __init__(self, cfg: IDRNNConfig):
        n, n_p, n_u, m = future_parts(cfg)
        self.parts = (n, n_p, n_u)  # where v_r, v_p and du end
        moves = cfg.delay * cfg.n_u if cfg.future_moves else 0
        q = cfg.n_y if cfg.controlled is None else len(cfg.controlled)
        self.observation, self.weights = np.empty(m), np.empty((q, m))
        self.changes = np.empty((move_plan.move_rows(cfg), cfg.n_u)) if moves else None
        self.work = rls.RLSWorkspace(m)
        self.plan = move_plan.PlanBuffers(cfg) if moves else None  # module .move_plan


def learn_future(ctrl: IDRNN, x: np.ndarray, v_r: np.ndarray, v_p: np.ndarray | None,
                 mu: float, changes: np.ndarray | None = None,
                 lam: float | None = None) -> bool:
    """[15] on a stacked observation: ``[W_fr W_fp W_fu offset]`` (the parts ``ctrl`` has) to
    ``x = y[k]`` on ``[v_r; v_p; du; 1]`` of ``delay`` ticks ago, ``v_p`` the perception that
    drove ``v_r`` (``future_from_perception``), ``du`` the changes of the actions after it and
    ``1`` the constant of the output's offset (``future_moves``, :func:`~.steps.action_changes`,
    :func:`~.move_plan.walk_offset`), by :func:`learn_readout` with line 1's ``mu`` and the
    forgetting factor ``lam`` (default ``lambda_f``), in place.  True on a reset of ``P_f``.

    Examples
    --------
    >>> import numpy as np
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> ctrl = IDRNN(seed=0, delay=2, n_r=2, future_from_perception=True, pr_init_std=0.0,
    ...             lambda_f=1.0)
    >>> learn_future(ctrl, np.array([3.0]), np.array([1.0, 0.0]), np.array([1.0]), 0.0)
    False
    >>> ctrl.state.W_fr.tolist(), ctrl.state.W_fp.tolist()
    ([[1.0, 0.0]], [[1.0]])
    """
    s, buf = ctrl.state, ctrl._future
    n, n_p, m = buf.parts
    v, W = buf.observation, buf.weights
    v[:n], W[:, :n] = v_r, s.W_fr
    if n_p > n:
        v[n:n_p], W[:, n:n_p] = v_p, s.W_fp
    if m > n_p:
        v[n_p:m], W[:, n_p:m] = changes.ravel(), s.W_fu
        v[m], W[:, m] = 1.0, s.offset
    reset = learn_readout(ctrl, "P_f", W, x, v, mu=mu,
                          lam=ctrl.lambda_f if lam is None else lam, work=buf.work)
    s.W_fr[...] = W[:, :n]
    if n_p > n:
        s.W_fp[...] = W[:, n:n_p]
    if m > n_p:
        s.W_fu[...] = W[:, n_p:m]
        s.offset[...] = W[:, m]
        if reset:  # P_f <- eta I: the offset closed again, as at the start
            move_plan.close_offset(s.P_f)
        move_plan.walk_offset(ctrl)
    return reset


class VariantBuffers:
    """Arrays a tick of a variant writes, allocated once: the stacked motor observation and
    weights, line 13's planned weights and perception and their RLS workspaces."""

    def __init__(self, cfg: IDRNNConfig):
        n, n_y, n_u = cfg.n_r, cfg.n_y, cfg.n_u
        q = n_y if cfg.controlled is None else len(cfg.controlled)
        m = n + (n_y if cfg.motor_from_perception else 0) + (q if cfg.motor_from_goal else 0)
        self.observation = np.empty(m)
        self.weights, self.stacked = np.empty((n_u, m)), np.empty((n_u, m))
        self.error = np.empty(n_u)
        self.W_pr, self.v_p = np.empty((n_y, n)), np.empty(n_y)
        self.prediction, self.error_p = np.empty(n_y), np.empty(n_y)
        self.work_a = rls.RLSWorkspace(m)
        self.work_p = rls.RLSWorkspace(n)
        self.planned = PlannedPerception(self.v_p)  # what plan_perception fills each tick


@dataclass(slots=True)
class PlannedPerception:
    """Lines 13 and 15 of a tick, formed by the plan of the fully connected variant: the
    weights after line 13 (``None`` where the plan left them, as a reset of ``P_p`` does), the
    RLS gain they came from, line 15's perception and, with the RLS step, the prediction
    ``W_pr v_r`` and error ``y - W_pr v_r`` it was formed from (with the weights before it);
    :func:`plan_perception` fills one per controller anew each tick."""

    v_p: np.ndarray
    W_pr: np.ndarray | None = None
    gain: rls.Gain | None = None
    prediction: np.ndarray | None = None
    error: np.ndarray | None = None


def motor_learning(ctrl: IDRNN, target: np.ndarray, v_r: np.ndarray, mu: float) -> MotorStep:
    """Line 9 [9] of a variant towards the (clipped) motor ``target`` from the activity
    ``v_r``, the state untouched: RLS on ``[v_r; v_p]`` (fully connected, line 1's ``mu`` of
    this tick; ``[v_r; v_p; v_g]`` with the goal read-out, ``v_g`` the goal the previous action
    was read with) or LMS on the same observation or on ``v_r``.

    Examples
    --------
    >>> import numpy as np
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> ctrl = IDRNN(seed=0, learning="lms", n_r=3, lms_rate_a=0.5)
    >>> m = motor_learning(ctrl, np.array([1.0]), np.ones(3), 0.0)
    >>> m.status.value, m.W_ar.tolist()
    ('learn', [[0.5, 0.5, 0.5]])
    """
    buf, w = ctrl._variant, ctrl._weights
    n, m = v_r.size, v_r.size + ctrl.n_y
    if ctrl.motor_from_perception:
        goal = ctrl.state.v_g if ctrl.motor_from_goal else None
        x = steps.motor_observation(v_r, ctrl.state.v_p, buf.observation, goal=goal)
        W = buf.stacked
        W[:, :n], W[:, n:m] = w.W_ar, w.W_ap
        if goal is not None:
            W[:, m:] = w.W_ag
    else:
        x, W = v_r, w.W_ar
    if ctrl.learning == "rls":
        k = steps.motor_gain_of_rls(ctrl.state.P_a, x, mu=mu,
                                    lam=ctrl.lambda_a, regularizer=ctrl.regularizer,
                                    work=buf.work_a, p_reset=ctrl.p_reset)
        if k is None:
            return MotorStep(MotorStatus.RESET, w.W_ar, W_ap=_w_ap(ctrl), W_ag=_w_ag(ctrl))
        W_new = steps.learned_motor_weights(W, target, x, k, out=buf.weights, error=buf.error)
    else:
        k, W_new = None, buf.weights
        W_new[...] = W
        np.subtract(target, W.dot(x), out=buf.error)
        steps.learn_readout_lms(W_new, target, x, rate=ctrl.lms_rate_a,
                                normalised=ctrl.learning == "nlms")
    W_ap = W_new[:, n:m] if ctrl.motor_from_perception else None
    W_ag = W_new[:, m:] if ctrl.motor_from_goal else None
    return MotorStep(MotorStatus.LEARN, W_new[:, :n], target, k, buf.error, x, W_new, W_ap,
                     W_ag)


def _w_ap(ctrl: IDRNN) -> np.ndarray | None:
    return ctrl._weights.W_ap if ctrl.motor_from_perception else None


def _w_ag(ctrl: IDRNN) -> np.ndarray | None:
    return ctrl._weights.W_ag if ctrl.motor_from_goal else None


def plan_perception(ctrl: IDRNN, y: np.ndarray, v_r: np.ndarray, mu: float
                    ) -> PlannedPerception:
    """Lines 13 and 15 of the fully connected variant's tick on the new reservoir ``v_r``,
    the state untouched: the weights line 13 will write (the RLS gain from ``P_p``, line 1's
    ``mu`` of this tick, or the LMS step) and the perception the action reads.

    Examples
    --------
    >>> import numpy as np
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> ctrl = IDRNN(seed=0, motor_from_perception=True, n_r=3).frozen()
    >>> plan_perception(ctrl, np.array([1.0]), np.zeros(3), 0.0).v_p
    array([0.5])
    """
    buf, w = ctrl._variant, ctrl._weights
    W, k, prediction, error = w.W_pr, None, None, None
    if ctrl.learn and ctrl.learning == "rls":
        k = steps.motor_gain_of_rls(ctrl.state.P_p, v_r, mu=mu,
                                    lam=ctrl.lambda_p, regularizer=ctrl.regularizer,
                                    work=buf.work_p, p_reset=ctrl.p_reset)
        if k is not None:  # else line 13 resets P_p and keeps W_pr
            prediction, error = buf.prediction, buf.error_p
            W = steps.learned_motor_weights(w.W_pr, y, v_r, k, out=buf.W_pr, error=error,
                                            product=prediction)
    elif ctrl.learn:
        W = buf.W_pr
        W[...] = w.W_pr
        steps.learn_readout_lms(W, y, v_r, rate=ctrl.lms_rate_p,
                                normalised=ctrl.learning == "nlms")
    v_p = steps.perception(W.dot(v_r, buf.v_p), y, alpha=ctrl.alpha, out=buf.v_p)
    planned = buf.planned
    planned.v_p, planned.W_pr, planned.gain = v_p, W if W is not w.W_pr else None, k
    planned.prediction, planned.error = prediction, error
    return planned


def add_perception(ctrl: IDRNN, u: np.ndarray, motor: MotorStep,
                   perceived: PlannedPerception, goal: np.ndarray | None = None) -> np.ndarray:
    """Line 16 [19] of the fully connected variant: ``u = W_ar v_r`` plus ``W_ap v_p`` (and
    ``W_ag goal`` with ``motor_from_goal``, ``goal`` the target shown this tick), with the
    motor weights of this tick and the planned perception, in place.

    Examples
    --------
    >>> import numpy as np
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> ctrl = IDRNN(seed=0, motor_from_perception=True)
    >>> add_perception(ctrl, np.array([1.0]), MotorStep(MotorStatus.OFF, ctrl.state.W_ar),
    ...                PlannedPerception(np.array([2.0])), np.array([0.5]))
    array([1.])
    """
    W_ap = motor.W_ap if motor.W_ap is not None else ctrl._weights.W_ap
    W_ag = None
    if ctrl.motor_from_goal:
        W_ag = motor.W_ag if motor.W_ag is not None else ctrl._weights.W_ag
    return steps.add_perception_action(u, W_ap, perceived.v_p, W_ag, goal)


def commit_motor(ctrl: IDRNN, motor: MotorStep, mu: float) -> None:
    """Line 9 [9] of a variant: the step :func:`motor_learning` formed, written to the state
    (for RLS also the update of ``P_a``, :func:`~ideomotor_ctrl.rls.rls_step`, with the
    ``mu`` it was formed with).

    Examples
    --------
    >>> import numpy as np
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> ctrl = IDRNN(seed=0, learning="lms", n_r=3, lms_rate_a=0.5)
    >>> commit_motor(ctrl, motor_learning(ctrl, np.array([1.0]), np.ones(3), 0.0), 0.0)
    >>> ctrl.state.W_ar.tolist()
    [[0.5, 0.5, 0.5]]
    """
    s = ctrl.state
    if ctrl.learning == "rls":
        rls.rls_step(s.P_a, motor.weights, motor.target, motor.observation,
                     mu=mu, lam=ctrl.lambda_a,
                     regularizer=ctrl.regularizer, symmetrize=ctrl.symmetrize,
                     work=ctrl._variant.work_a, precomputed=motor.gain,
                     trace_max=ctrl.p_a_trace_max, error=motor.error,
                     new_weights=motor.weights)
    s.W_ar[...] = motor.W_ar
    if motor.W_ap is not None:
        s.W_ap[...] = motor.W_ap
    if motor.W_ag is not None:
        s.W_ag[...] = motor.W_ag


def learn_readout(ctrl: IDRNN, p_name: str, W: np.ndarray, x: np.ndarray, v: np.ndarray, *,
                  mu: float, lam: float, error: np.ndarray | None = None,
                  planned: PlannedPerception | None = None,
                  work: rls.RLSWorkspace | None = None) -> bool:
    """Line 13 [14] or [15] of ``ctrl``: the RLS step on ``P`` named ``p_name``
    (:func:`~.steps.learn_readout`; ``work``: an RLS workspace of ``v``'s size, default
    ``ctrl``'s of ``n_r``) or the LMS step (:func:`~.steps.learn_readout_lms`); where the fully
    connected plan formed the step (``planned``), its weights.  True on a reset of ``P``.

    Examples
    --------
    >>> import numpy as np
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> ctrl = IDRNN(seed=0, learning="lms", n_r=2, lms_rate_p=0.5)
    >>> W = np.zeros((1, 2))
    >>> learn_readout(ctrl, "P_p", W, np.array([1.0]), np.array([1.0, 0.0]), mu=0.0, lam=1.0)
    False
    >>> W.tolist()
    [[0.5, 0.0]]
    """
    if ctrl.learning == "rls":
        fresh = planned is not None and planned.W_pr is not None
        return steps.learn_readout(getattr(ctrl.state, p_name), W, x, v, mu=mu, lam=lam,
                                   regularizer=ctrl.regularizer, symmetrize=ctrl.symmetrize,
                                   work=ctrl._work if work is None else work, eta=ctrl.eta,
                                   p_reset=ctrl.p_reset,
                                   error=error, precomputed=planned.gain if fresh else None,
                                   new_weights=planned.W_pr if fresh else None)
    if planned is not None and planned.W_pr is not None:
        W[...] = planned.W_pr
    else:
        steps.learn_readout_lms(W, x, v, rate=ctrl.lms_rate_p,
                                normalised=ctrl.learning == "nlms")
    return False
