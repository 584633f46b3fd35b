"""Line 8's plan with ``future_moves`` (not in the paper): the moves the reference drives over
Algorithm 3's horizon, and the output disturbance fed back in holds.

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

A load the model does not know shows as its error at the horizon, ``e[k] = y[k] - (W_fr
v_r[k - delta] + W_fu du[k - delta])``: dynamic matrix control's output disturbance (Cutler and
Ramaker 1980).  Line 8 aims at ``r - beta d[k]`` (``beta = future_innovation``), ``d`` the
error low-passed (pole :data:`INNOVATION_FILTER` a tick), once the reference has held still
:data:`INNOVATION_HOLD` horizons: after a set-point change the model's error is its own, not
a load's.

A load the model does not know also biases [15]'s fit: in closed loop the actions that reject
it come with an output that does not move, and the read-out learns that they do nothing (the
motor gain falls, and the loop shakes ever harder on it).  [15] therefore also reads a constant,
whose weight ``offset`` is the output's offset, added to every prediction over the horizon.  Its
variance in ``P_f`` starts at :data:`OFFSET_PRIOR`, 0, so that until a load the fit is the one
without it; where the disturbance fed back stands out in a hold (its square above
:data:`OFFSET_SURPRISE` times its running mean over the hold's other ticks), the variance grows
by ``offset_walk`` a tick (:func:`walk_offset`): the covariance resetting of RLS on a
detected change (Goodwin and Sin 1984), so the fit puts the new offset on the constant, and not
on the actions' weights (an integrating output disturbance, as offset-free model predictive
control estimates one, Muske and Badgwell 2002).

A plant's response to a move may depend on where the action stands (the heating tank's static
gain at its lowest flow is 25 times that at its highest), while ``W_fu du`` is one linear
response.  With ``scaled_weight`` ``s > 0`` [15] also reads the moves scaled by where the
action stood before them, ``c du[t]`` with ``c = s (u[t - 1] - ubar) / h``, ``h`` half the
action's range, ``ubar`` the actions' running mean (pole :data:`ACTION_MEAN_POLE`, the exact
mean over the first ticks): the response's first-order change with the operating point, as a
bilinear model has it (Mohler 1973).  Centred on the mean, the scaled
moves are nearly uncorrelated with the moves where the action keeps near one level, as on a
linear plant's sine, where they would otherwise be nearly collinear with them; weighted by
``s``, their weights have ``s^2`` times the prior variance and ``1 / s^2`` times the
regularisation of the moves' own, so the fit leans on them only where the data ask for them.
Line 8 plans the reference's moves the same way, at the action of the tick before.  On by
default at ``s = 0.1`` (:data:`~.defaults.SCALED_WEIGHT`).

An open-loop model may remember longer than the perception, which must track: [15] forgets at
``lambda_p`` until :data:`SHORT_MEMORY_TICKS` past the warm-up (the babbling's excursions
forgotten), then at ``lambda_f`` (:func:`forgetting`), for a read-out fit over the last 100
ticks of closed loop takes a load's offset for the action's effect.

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
from . import steps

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
#: The pole per tick of the low-pass on the horizon's error, the output disturbance line 8 feeds
#: back (studies/control_tasks/future_moves.md).
INNOVATION_FILTER = 0.9
#: The horizons (``delay`` ticks each) a reference holds still before line 8 feeds it back
#: (studies/control_tasks/innovation_hold.md: 5 and 20 measured no better).
INNOVATION_HOLD = 10
#: The offset's variance in ``P_f`` at start: no offset expected before a load.
OFFSET_PRIOR = 0.0
#: How far the squared disturbance stands out of its running mean in a hold, as a ratio
#: (studies/control_tasks/output_offset.py: 10 to 100 measured alike in scratch).
OFFSET_SURPRISE = 30.0
#: The pole per tick of the running mean of the squared disturbance.
POWER_POLE = 0.99
#: The ticks after the warm-up through which [15] forgets at ``lambda_p`` (the babbling's
#: excursions and the first closed-loop transients forgotten), at ``lambda_f`` afterwards
#: (studies/control_tasks/future_moves.md).
SHORT_MEMORY_TICKS = 500
#: The pole per tick of the action's running mean the scaled moves are centred on.
ACTION_MEAN_POLE = 0.999


def forgetting(ctrl: IDRNN, tick: int) -> float:
    """[15]'s forgetting factor at ``tick``: ``lambda_p`` until :data:`SHORT_MEMORY_TICKS` past
    the warm-up, then ``lambda_f``, the open-loop predictor's longer memory (a read-out fit over
    few ticks of closed loop takes a load's offset for the action's effect).

    Examples
    --------
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> ctrl = IDRNN(seed=0, delay=20, future_moves=True, warmup=100)
    >>> forgetting(ctrl, 599), forgetting(ctrl, 600)
    (0.99, 0.997)
    """
    late = tick >= ctrl.warmup + SHORT_MEMORY_TICKS
    return ctrl.lambda_f if late else ctrl.lambda_p


def move_rows(cfg: IDRNNConfig) -> int:
    """The rows of [15]'s moves: ``delay`` changes of the actions, and as many scaled ones with
    a ``scaled_weight`` above 0.

    Examples
    --------
    >>> from ideomotor_ctrl.controllers.idrnn.config import IDRNNConfig
    >>> move_rows(IDRNNConfig(delay=20).resolved()), move_rows(IDRNNConfig(delay=20,
    ...                                                                    scaled_weight=0.0))
    (40, 20)
    """
    return 2 * cfg.delay if cfg.scaled_weight else cfg.delay


def action_scale(u: np.ndarray, mean: np.ndarray, bounds: tuple[np.ndarray, np.ndarray],
                 weight: float) -> np.ndarray:
    """``c = s (u - ubar) / h``: where the action ``u`` stands from its running ``mean``, in half
    ranges ``h`` of the action's ``bounds``, weighted by ``s`` = ``weight`` (``scaled_weight``).

    Examples
    --------
    >>> action_scale(np.array([1.0]), np.zeros(1), (np.array([-2.0]), np.array([2.0])), 0.1)
    array([0.05])
    """
    lo, hi = bounds
    return (weight / (0.5 * (hi - lo))) * (u - mean)


def scale_moves(ctrl: IDRNN, moves: np.ndarray, u_before: np.ndarray) -> np.ndarray:
    """``moves[delay:] = c moves[:delay]``, in place (``moves``: ``2 delay`` rows of ``n_u``;
    ``c`` the :func:`action_scale` of ``u_before``, the action before them, from the actions'
    running mean; with a ``scaled_weight`` above 0 only)."""
    d = ctrl.delay
    c = action_scale(u_before, ctrl.state.action_mean, ctrl._bounds(), ctrl.scaled_weight)
    np.multiply(moves[:d], c, out=moves[d:])
    return moves


def moves_after(ctrl: IDRNN, tick: int) -> np.ndarray:
    """[15]'s moves at ``tick``, into the controller's buffer of :func:`move_rows` rows: the
    changes of the actions after the activity of ``tick - delay``
    (:func:`~.steps.action_changes`), and with a ``scaled_weight`` above 0 those scaled at the
    action before them (:func:`scale_moves`)."""
    s, moves = ctrl.state, ctrl._future.changes
    steps.action_changes(s.history_u, tick, moves[:ctrl.delay])
    if ctrl.scaled_weight:
        scale_moves(ctrl, moves, s.history_u[tick % s.history_u.shape[0]])
    return moves


def commit_action_mean(ctrl: IDRNN, u: np.ndarray, tick: int) -> None:
    """The action's running mean with ``u[tick]`` (the scaled moves'): the mean of the
    actions so far while ``1 - 1 / (tick + 1)`` is below :data:`ACTION_MEAN_POLE`, then
    low-passed at that pole."""
    pole = min(ACTION_MEAN_POLE, 1.0 - 1.0 / (tick + 1))
    m = ctrl.state.action_mean
    m *= pole
    m += (1.0 - pole) * u


def walk_offset(ctrl: IDRNN) -> None:
    """After [15]'s step in a hold (:func:`fed_back`): ``P_f``'s variance of the output's offset
    (its last row and column) grown by ``offset_walk`` where the squared disturbance ``|d|^2``
    stands out, above :data:`OFFSET_SURPRISE` times its running mean (pole :data:`POWER_POLE`);
    else that mean updated.

    Examples
    --------
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> ctrl = IDRNN(seed=0, delay=20, n_r=4)
    >>> s = ctrl.state
    >>> s.innovation_held[()] = 200.0  # ten horizons of a held reference
    >>> s.innovation[...], s.disturbance_power[()] = 0.01, 1e-4  # as usual
    >>> walk_offset(ctrl)
    >>> float(s.P_f[-1, -1]), round(float(s.disturbance_power), 8)  # no variance before a load
    (0.0, 0.0001)
    >>> s.innovation[...] = 0.1  # a load: 100 times the usual power
    >>> walk_offset(ctrl)
    >>> float(s.P_f[-1, -1]) == ctrl.offset_walk == 1.0
    True
    """
    if not (ctrl.future_innovation and fed_back(ctrl)):
        return
    s = ctrl.state
    power, mean = float(s.innovation.dot(s.innovation)), float(s.disturbance_power)
    if mean and power > OFFSET_SURPRISE * mean:
        s.P_f[-1, -1] += ctrl.offset_walk
    else:
        s.disturbance_power[()] = POWER_POLE * mean + (1.0 - POWER_POLE) * power if mean else power


def close_offset(P_f: np.ndarray) -> None:
    """``P_f``'s variance of the output's offset (its last row and column) back to
    :data:`OFFSET_PRIOR`, in place: at the start, and after a reset of ``P_f`` to ``eta I``
    (the ``p_reset`` remedy), which would otherwise open the offset to the whole error.

    Examples
    --------
    >>> P = np.eye(3)
    >>> close_offset(P)
    >>> P.diagonal().tolist()
    [1.0, 1.0, 0.0]
    """
    P_f[-1, :] = 0.0
    P_f[:, -1] = 0.0
    P_f[-1, -1] = OFFSET_PRIOR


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
        self.changes = np.empty(CHANGES * q)
        self.moves = np.empty(move_rows(cfg) * cfg.n_u)  # planned, and scaled
        self.work = rls.RLSWorkspace(CHANGES * q)
        self.disturbance = np.empty(q)


def goal_changes(history_g: np.ndarray, tick: int, out: np.ndarray) -> np.ndarray:
    """``g[tick] = [r[tick] - r[tick - 1]; ...; r[tick - m + 1] - r[tick - m]]`` from the ring
    ``history_g`` (``r[s]`` at row ``s % rows``), into ``out``."""
    n, q = history_g.shape[0], history_g.shape[1]
    for j in range(CHANGES):
        np.subtract(history_g[(tick - j) % n], history_g[(tick - j - 1) % n],
                    out=out[j * q:(j + 1) * q])
    return out


def add_planned_effect(ctrl: IDRNN, tick: int, prediction: np.ndarray) -> np.ndarray:
    """``prediction += offset + W_fu W_ug g[tick - 1]``, in place: the output's offset and the
    effect at the horizon of the moves the reference drives, as line 8 of ``tick`` plans them
    (no moves before ``m + 1`` ticks; scaled at ``u[tick - 1]`` too, :func:`scale_moves`)."""
    s, buf = ctrl.state, ctrl._future.plan
    prediction += s.offset
    if tick <= CHANGES:
        return prediction
    g = goal_changes(s.history_g, tick - 1, buf.changes)
    s.W_ug.dot(g, buf.moves[:ctrl.delay * ctrl.n_u])
    if ctrl.scaled_weight:
        scale_moves(ctrl, buf.moves.reshape(-1, ctrl.n_u),
                    s.history_u[(tick - 1) % s.history_u.shape[0]])
    prediction += s.W_fu.dot(buf.moves)
    return prediction


def learn_plan(ctrl: IDRNN, changes: np.ndarray, tick: int) -> None:
    """The plan's RLS step at ``tick``: ``W_ug`` to the actions' changes ``du[t]`` after the
    activity of ``t = tick - delay`` (:func:`~.steps.action_changes`) on ``g[t - 1]``."""
    t = tick - ctrl.delay
    if t <= CHANGES:
        return
    s, buf = ctrl.state, ctrl._future.plan
    g = goal_changes(s.history_g, t - 1, buf.changes)
    rls.rls_step(s.P_g, s.W_ug, changes[:ctrl.delay].ravel(), g, mu=0.0, lam=FORGETTING,
                 work=buf.work)


def disturbance(ctrl: IDRNN, y_controlled: np.ndarray, tick: int,
                W_fp: np.ndarray | None) -> np.ndarray:
    """``d[tick]``: the state's ``d`` low-passed with the horizon's error ``y[tick] - (W_fr
    v_r[t] + W_fp v_p[t] + W_fu du[t] + offset)``, ``t = tick - delay``, on the weights before
    [15]'s step (``W_fp``: :func:`~.variants.future_perception`; a buffer, overwritten by the
    next call; ``tick >= delay``)."""
    s, buf, d = ctrl.state, ctrl._future, ctrl.delay
    past = steps.oldest_slot(tick, d)
    error = steps.horizon_error(y_controlled, s.W_fr, s.history[past], W_fp,
                                None if W_fp is None else s.history_p[past])
    error -= s.W_fu.dot(moves_after(ctrl, tick).ravel())
    error -= s.offset
    out = buf.plan.disturbance
    np.multiply(s.innovation, INNOVATION_FILTER, out=out)
    out += (1.0 - INNOVATION_FILTER) * error
    return out


def fed_back(ctrl: IDRNN) -> bool:
    """Whether line 8 feeds the disturbance back: the reference has held still
    :data:`INNOVATION_HOLD` horizons before this tick."""
    return bool(ctrl.state.innovation_held >= INNOVATION_HOLD * ctrl.delay)


def commit_disturbance(ctrl: IDRNN, y_controlled: np.ndarray, r: np.ndarray, tick: int,
                       formed: np.ndarray | None, W_fp: np.ndarray | None) -> None:
    """The tick's :func:`disturbance` into the state (before [15]'s step): ``formed``, line 8's
    of this tick, or formed here where line 8 did not run (warm-up); and the ticks the
    reference ``r`` (as given) has held still (before ``r`` joins the ring of references)."""
    s = ctrl.state
    if tick >= ctrl.delay:
        s.innovation[...] = (formed if formed is not None
                             else disturbance(ctrl, y_controlled, tick, W_fp))
    last = s.history_g[(tick - 1) % s.history_g.shape[0]]
    s.innovation_held[()] = (s.innovation_held + 1.0
                             if tick and r.tolist() == last.tolist() else 0.0)


__all__ = ["ACTION_MEAN_POLE", "CHANGES", "FORGETTING", "INNOVATION_FILTER", "INNOVATION_HOLD",
           "OFFSET_PRIOR", "OFFSET_SURPRISE", "POWER_POLE", "PRIOR",
           "SHORT_MEMORY_TICKS", "action_scale",
           "add_planned_effect", "commit_action_mean", "commit_disturbance", "disturbance",
           "fed_back", "forgetting", "goal_changes", "learn_plan", "move_rows", "moves_after",
           "rows", "scale_moves", "walk_offset"]
