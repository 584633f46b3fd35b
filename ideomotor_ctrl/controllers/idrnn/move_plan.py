"""The moves the reference drives, planned over Algorithm 3's horizon with ``future_moves``
(not in the paper).

With ``future_moves`` the future read-out predicts ``y[t + delta]`` from the activity and the
changes of the actions after it, ``du[t] = [u[t + j] - u[t - 1]]`` for ``j < delta``
(:func:`~.variants.learn_future`).  Line 8 holding the action (``du = 0``) sees the error of a
hold, which a read-out fit in closed loop does not, but it lags a moving reference: a sine or a
ramp needs the action to keep moving over the horizon.  The moves a loop makes split into those
its reference drives and those its errors drive.  The first are learned from the reference
alone, by RLS::

    du[t]  ~  W_ug g[t - 1],   g[s] = [r[s] - r[s - 1]; ...; r[s - m + 1] - r[s - m]]

with ``r[s]`` the reference shown at tick ``s`` (before the integral action's shift) and ``m =``
:data:`CHANGES`; line 8 plans them, ``yhat = W_fr v_r + W_fu W_ug g[t - 1]``, and leaves the
second to its own action.  A reference held for ``m`` ticks gives ``g = 0``: the plan is the
action held.  Line 8 of tick ``t`` forms the action the activity of tick ``t`` should have come
with (the ideomotor hindsight of the paper), the one after ``u[t - 1]``, so its plan is
``du[t]`` from ``g[t - 1]``, as learned.

Examples
--------
>>> import numpy as np
>>> ring = np.array([[0.0], [1.0], [3.0], [6.0]])  # r[0..3], rows = delay 0 + m 3 + 1
>>> goal_changes(ring, 3, np.empty(3)).tolist()  # r[3] - r[2], r[2] - r[1], r[1] - r[0]
[3.0, 2.0, 1.0]
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ... import rls

if TYPE_CHECKING:
    from .config import IDRNNConfig
    from .controller import IDRNN

#: ``m``: the changes of the reference the plan reads (a sine's next change is a linear
#: function of its last two; studies/control_tasks/future_moves.md).
CHANGES = 3
#: The forgetting factor of the plan's RLS.
FORGETTING = 0.995
#: ``P_g <- PRIOR I`` at start: a reference's change per tick is small (a sine of period 100 and
#: amplitude 1 moves at most 0.063 a tick), so the plan's weights start free to move.
PRIOR = 100.0


def rows(delay: int) -> int:
    """The rows of the ring of references: ``r[k - delay - m - 1] .. r[k - 1]`` at tick ``k``
    (``r[s]`` at row ``s % rows``), what [15]'s plan step reads before ``r[k]`` is written.

    Examples
    --------
    >>> rows(20)
    24
    """
    return delay + CHANGES + 1


class PlanBuffers:
    """Arrays the plan writes, allocated once: the reference's changes, the planned moves and
    the RLS workspace of ``P_g``."""

    def __init__(self, cfg: IDRNNConfig):
        q = cfg.n_y if cfg.controlled is None else len(cfg.controlled)
        self.changes, self.moves = np.empty(CHANGES * q), np.empty(cfg.delay * cfg.n_u)
        self.work = rls.RLSWorkspace(CHANGES * q)


def goal_changes(history_g: np.ndarray, tick: int, out: np.ndarray) -> np.ndarray:
    """``g[tick] = [r[tick] - r[tick - 1]; ...; r[tick - m + 1] - r[tick - m]]`` from the ring
    ``history_g`` (``r[s]`` at row ``s % rows``), into ``out``."""
    n, q = history_g.shape[0], history_g.shape[1]
    for j in range(CHANGES):
        np.subtract(history_g[(tick - j) % n], history_g[(tick - j - 1) % n],
                    out=out[j * q:(j + 1) * q])
    return out


def add_planned_effect(ctrl: IDRNN, tick: int, prediction: np.ndarray) -> np.ndarray:
    """``prediction += W_fu W_ug g[tick - 1]``, in place: the effect at the horizon of the moves
    the reference drives, as line 8 of ``tick`` plans them (nothing before ``m + 1`` ticks)."""
    if tick <= CHANGES:
        return prediction
    s, buf = ctrl.state, ctrl._future.plan
    g = goal_changes(s.history_g, tick - 1, buf.changes)
    prediction += s.W_fu.dot(s.W_ug.dot(g, buf.moves))
    return prediction


def learn_plan(ctrl: IDRNN, changes: np.ndarray, tick: int) -> None:
    """The plan's RLS step at ``tick``: ``W_ug`` to the actions' changes ``du[t]`` after the
    activity of ``t = tick - delay`` (:func:`~.steps.action_changes`) on ``g[t - 1]``."""
    t = tick - ctrl.delay
    if t <= CHANGES:
        return
    s, buf = ctrl.state, ctrl._future.plan
    g = goal_changes(s.history_g, t - 1, buf.changes)
    rls.rls_step(s.P_g, s.W_ug, changes.ravel(), g, mu=0.0, lam=FORGETTING, work=buf.work)


__all__ = ["CHANGES", "FORGETTING", "PRIOR", "add_planned_effect", "goal_changes",
           "learn_plan", "rows"]
