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

from . import steps
from .steps import MotorStatus, MotorStep

if TYPE_CHECKING:
    from .controller import IDRNN


@dataclass
class TickPlan:
    """A planned tick: the activity it ran from, motor learning, the action."""

    v_r: np.ndarray  # the activity lines 8-9 and 11 ran from (rolled through the dead time)
    v_act: np.ndarray  # line 11's reservoir, from which the action is read
    v_now: np.ndarray | None  # the dead-time form: the reservoir of tick k
    prediction: np.ndarray | None  # the dead-time form: W_pr v_now
    motor: MotorStep
    u: np.ndarray


def motor_step(ctrl: IDRNN, y: np.ndarray, r: np.ndarray, tick: int, v_r: np.ndarray,
               drive: np.ndarray, error: np.ndarray | None) -> MotorStep:
    """Lines 8-9 of ``ctrl`` at ``tick`` from the activity ``v_r``, its ``drive`` and the
    perception's ``error`` (the dead-time form's, else ``None``), ``P_a`` untouched (O(n_r^2)).

    Examples
    --------
    >>> import numpy as np
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> ctrl = IDRNN(seed=0)
    >>> motor_step(ctrl, np.zeros(1), np.zeros(1), 0, ctrl.state.v_r, np.zeros(100),
    ...            None).status.value
    'off'
    """
    W_ar = ctrl._weights.W_ar
    if not ctrl.learn or tick < ctrl.warmup:
        return MotorStep(MotorStatus.OFF, W_ar)
    W = ctrl._readout()
    M = steps.motor_gain(W, ctrl.W_ra)
    tau, beta = ctrl.reservoir.tau, ctrl.innovation if not ctrl.delay else 0.0
    free = steps.free_prediction(W, ctrl.reservoir, v_r, drive, out=ctrl._v_free)
    if beta and error is None:
        error = steps.prediction_error(y[ctrl.controlled], free, M, ctrl.state.v_a, tau=tau)
    target = steps.motor_target(M, free, r, tau=tau,
                                divide_by_tau=ctrl.motor_target == "derivation",
                                innovation=beta, error=error)
    target = ctrl.actuation.limit(target, ctrl._bounds())
    k = steps.motor_gain_of_rls(ctrl.state.P_a, v_r, mu=ctrl._mu(ctrl.mu_a, tick),
                                lam=ctrl.lambda_a, regularizer=ctrl.regularizer,
                                work=ctrl._work, p_reset=ctrl.p_reset)
    if k is None:
        return MotorStep(MotorStatus.RESET, W_ar)
    return MotorStep(MotorStatus.LEARN, steps.learned_motor_weights(W_ar, target, v_r, k),
                     target, k)


def plan(ctrl: IDRNN, y: np.ndarray, r: np.ndarray) -> TickPlan:
    """``ctrl``'s tick from ``(y, r)``: motor learning and the action, the state untouched."""
    s, tick = ctrl.state, ctrl.tick
    v_r, v_p, error, v_now, prediction = s.v_r, s.v_p, None, None, None
    if ctrl.dead_time:
        v_r, v_p, v_now, prediction = steps.roll_through_dead_time(
            ctrl.reservoir, s.v_r, s.v_p, s.pipeline, ctrl._weights.W_pr, y,
            alpha=ctrl.alpha)
        error = y[ctrl.controlled] - prediction[ctrl.controlled]
    drive = ctrl.reservoir.drive(v_r, v_p, ctrl.W_rp, out=ctrl._h)
    motor = motor_step(ctrl, y, r, tick, v_r, drive, error)
    v_act = steps.reservoir_with_action(ctrl.reservoir, v_r, drive, ctrl.W_ra, s.v_a)
    if ctrl.learn and tick < ctrl.warmup:
        u = ctrl._babble[tick].copy()
    else:
        u = ctrl.actuation.limit(steps.action(motor.W_ar, v_act), ctrl._bounds(), s.v_a)
    return TickPlan(v_r, v_act, v_now, prediction, motor, u)
