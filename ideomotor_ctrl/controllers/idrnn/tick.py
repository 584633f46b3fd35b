"""One tick of the IDRNN planned without touching its state: the activity lines 8-9 run from,
motor learning (lines 8-9) formed as a :class:`~.steps.MotorStep` and the action (lines 11 and
16).  :meth:`~.controller.IDRNN.step` commits a plan; :meth:`~.controller.IDRNN.output` returns
its action.

Examples
--------
>>> import numpy as np
>>> from ideomotor_ctrl.controllers.idrnn import IDRNN
>>> ctrl = IDRNN(seed=0, warmup=0)
>>> p = plan(ctrl, np.array([0.1]), np.array([0.2]))
>>> p.motor.status.value, bool(np.array_equal(p.u, ctrl.step([0.1], [0.2])))
('learn', True)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import move_plan, reward, steps, surprise, variants
from .dead_time import RollWorkspace, roll_through_dead_time
from .steps import MotorStatus, MotorStep

if TYPE_CHECKING:
    from .controller import IDRNN


#: The mus of a tick without line 1 (:func:`plan`).
NO_LINE1 = (0.0, 0.0, 0.0)


class TickBuffers:
    """Every array a tick of an IDRNN writes outside its state, allocated once
    (:func:`plan` and :meth:`~.controller.IDRNN.step` allocate nothing else of size ``n_r``)."""

    def __init__(self, n_r: int, n_y: int, n_u: int, q: int, dead_time: int = 0):
        self.drive, self.free_state, self.v_act = np.empty(n_r), np.empty(n_r), np.empty(n_r)
        self.free, self.M = np.empty(q), np.empty((q, n_u))
        self.W_ar, self.motor_error = np.empty((n_u, n_r)), np.empty(n_u)
        self.u = np.empty(n_u)
        self.prediction, self.perception_error = np.empty(n_y), np.empty(n_y)
        self.shown, self.integral_error = np.empty(q), np.empty(q)  # module .integral
        self.due = np.empty(q)
        self.seen = np.empty(n_y)  # module .surprise: y[k] - W_pr v_r
        self.roll = RollWorkspace(n_r, n_y, n_u, dead_time)
        self.plan = TickPlan()  # what plan() returns, filled anew by each plan


@dataclass(slots=True)
class TickPlan:
    """A planned tick: the activity it ran from, motor learning, the action (one object per
    controller, :attr:`TickBuffers.plan`, overwritten by the next plan)."""

    v_r: np.ndarray | None = None  # the activity lines 8-9 and 11 ran from (rolled through the
    #                                dead time)
    v_act: np.ndarray | None = None  # line 11's reservoir, from which the action is read
    v_now: np.ndarray | None = None  # the dead-time form: the reservoir of tick k
    prediction: np.ndarray | None = None  # the dead-time form: W_pr v_now
    motor: MotorStep | None = None
    u: np.ndarray | None = None
    perception: variants.PlannedPerception | None = None  # the fully connected variant's
    mus: tuple[float, float, float] = NO_LINE1  # line 1's (mu_a, mu_p, mu_f)
    error2: float = 0.0  # module .surprise: the perception's squared error on y[k]
    disturbance: np.ndarray | None = None  # module .move_plan: d[k], where line 8 formed it
    surprised: bool = False  # and whether the action is line 8's target for it


def motor_step(ctrl: IDRNN, y: np.ndarray, r: np.ndarray, tick: int, v_r: np.ndarray,
               drive: np.ndarray, error: np.ndarray | None, mu: float,
               bounds: tuple[np.ndarray, np.ndarray]) -> MotorStep:
    """Lines 8-9 of ``ctrl`` at ``tick`` from the activity ``v_r``, its ``drive`` and the
    perception's ``error`` (the dead-time form's, else ``None``), ``P_a`` untouched (O(n_r^2));
    ``mu``: line 1's ``mu_a`` at ``tick`` (:attr:`TickPlan.mus`), ``bounds``: the action range
    in use.

    Examples
    --------
    >>> import numpy as np
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> ctrl = IDRNN(seed=0)
    >>> motor_step(ctrl, np.zeros(1), np.zeros(1), 0, ctrl.state.v_r, np.zeros(100),
    ...            None, 0.0, ctrl.action_range).status.value
    'off'
    """
    W_ar = ctrl._weights.W_ar
    if not ctrl.learn or tick < ctrl.warmup:
        return MotorStep(MotorStatus.OFF, W_ar)
    buf = ctrl._buffers
    W = ctrl._readout()
    M = steps.motor_gain(W, ctrl.W_ra, out=buf.M)
    if ctrl.motor_goal == "reward":  # line 8 raises the predicted reward (module .reward)
        target = reward.reward_motor_target(M, ctrl.state.v_a, step=ctrl.reward_step)
    else:
        tau, beta = ctrl.reservoir.tau, ctrl.innovation  # 0 in Algorithm 3 (config)
        W_fp = variants.future_perception(ctrl) if ctrl.delay else None  # Algorithm 3's
        free = steps.free_prediction(W, ctrl.reservoir, v_r, drive, out=buf.free_state,
                                     into=buf.free, W_fp=W_fp,
                                     v_p=ctrl.state.v_p)  # the perception driving it
        if ctrl.future_moves:  # and the moves the reference drives (module .move_plan)
            move_plan.add_planned_effect(ctrl, tick, free)
        y_c = y if ctrl._controls_all else y[ctrl.controlled]
        if ctrl.delay and ctrl.future_innovation and tick >= ctrl.delay:
            beta, s = ctrl.future_innovation, ctrl.state
            if ctrl.future_moves:  # the output disturbance, fed back in holds (.move_plan)
                error = buf.plan.disturbance = move_plan.disturbance(ctrl, y_c, tick, W_fp)
                beta = beta if move_plan.fed_back(ctrl) else 0.0
            else:
                past = steps.oldest_slot(tick, ctrl.delay)  # the activity of tick - delay
                error = steps.horizon_error(y_c, W, s.history[past], W_fp,
                                            None if W_fp is None else s.history_p[past])
        elif beta and error is None:
            error = steps.prediction_error(y_c, free, M, ctrl.state.v_a, tau=tau)
        if ctrl.trajectory_pole:  # the output line 8 aims at, delay (or 1 + dead_time) ahead
            r = steps.reference_trajectory(r, y_c, ctrl.trajectory_pole,
                                           ctrl.delay or 1 + ctrl.dead_time)
        target = steps.motor_target(M, free, r, tau=tau,
                                    divide_by_tau=ctrl.motor_target == "derivation",
                                    innovation=beta, error=error,
                                    damping=ctrl.motor_damping)
    target = ctrl.actuation.limit(target, bounds)
    if ctrl._variant is not None:  # LMS or the fully connected variant
        return variants.motor_learning(ctrl, target, v_r, mu)
    k = steps.motor_gain_of_rls(ctrl.state.P_a, v_r, mu=mu,
                                lam=ctrl.lambda_a, regularizer=ctrl.regularizer,
                                work=ctrl._work, p_reset=ctrl.p_reset)
    if k is None:
        return MotorStep(MotorStatus.RESET, W_ar)
    W_new = steps.learned_motor_weights(W_ar, target, v_r, k, out=buf.W_ar,
                                        error=buf.motor_error)
    return MotorStep(MotorStatus.LEARN, W_new, target, k, buf.motor_error)


def plan(ctrl: IDRNN, y: np.ndarray, r: np.ndarray, tick: int | None = None) -> TickPlan:
    """``ctrl``'s tick from ``(y, r)``: motor learning and the action, the state untouched
    (the plan and its arrays are ``ctrl``'s buffers, overwritten by the next plan); ``tick``:
    ``ctrl.tick``, when the caller has it."""
    s, buf = ctrl.state, ctrl._buffers
    if tick is None:
        tick = ctrl.tick
    # line 1's (mu_a, mu_p, mu_f) at tick: mu K every K = regularize_every ticks, else 0
    mus = ctrl._line1_mus if tick % ctrl.regularize_every == 0 else NO_LINE1
    bounds = ctrl._bounds()
    v_r, v_p, error, v_now, prediction = s.v_r, s.v_p, None, None, None
    buf.plan.disturbance = None  # line 8 sets it (module .move_plan)
    if ctrl.dead_time:
        v_r, v_p, v_now, prediction = roll_through_dead_time(
            ctrl.reservoir, s.v_r, s.v_p, s.pipeline, ctrl._weights.W_pr, y,
            alpha=ctrl.alpha, work=buf.roll)
        error = (y - prediction if ctrl._controls_all
                 else y[ctrl.controlled] - prediction[ctrl.controlled])
    drive = ctrl.reservoir.drive(v_r, v_p, ctrl.W_rp, out=buf.drive)
    motor = motor_step(ctrl, y, r, tick, v_r, drive, error, mus[0], bounds)
    v_act = steps.reservoir_with_action(ctrl.reservoir, v_r, drive, ctrl.W_ra, s.v_a,
                                        out=buf.v_act)
    perceived = None
    if ctrl.learn and tick < ctrl.warmup:
        u = buf.u
        u[...] = ctrl._babble[tick]
    else:
        u = steps.action(motor.W_ar, v_act, out=buf.u)
        if ctrl.motor_from_perception:  # line 16 + W_ap v_p, v_p of lines 13 and 15
            perceived = variants.plan_perception(ctrl, y, v_act, mus[1])
            variants.add_perception(ctrl, u, motor, perceived, r)
        u = ctrl.actuation.limit(u, bounds, s.v_a)
    p = buf.plan
    p.error2, p.surprised = 0.0, False
    if ctrl._surprise and tick >= ctrl.warmup:  # module .surprise
        error = (perceived.error if perceived is not None and perceived.error is not None
                 else np.subtract(y, ctrl._weights.W_pr.dot(v_act, buf.seen), out=buf.seen))
        p.error2 = float(error.dot(error))  # the fully connected plan's y - W_pr v_r, reused
        if (tick > ctrl.warmup and motor.target is not None
                and surprise.acts(s.surprise, p.error2, ratio=ctrl.surprise_ratio,
                                  hold=ctrl.surprise_hold)):
            p.surprised = True
            u[...] = motor.target
            u = ctrl.actuation.limit(u, bounds, s.v_a)
    p.v_r, p.v_act, p.v_now, p.prediction = v_r, v_act, v_now, prediction
    p.motor, p.u, p.perception, p.mus = motor, u, perceived, mus
    return p
