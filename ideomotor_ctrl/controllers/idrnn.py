"""The ideomotor recurrent neural network (IDRNN): Algorithm 2, and Algorithm 3 (delayed).

Names.  Outside, the package speaks python-control; inside, this module keeps the paper's names:

============================  =================  =================================
paper                         outside            here
============================  =================  =================================
stimuli ``u_t``               ``y`` (measured)   ``y``
action ``v^a_t``              ``u``              ``v_a``
target ``z_t``                ``r``              ``r``
reservoir, perception, future internal           ``v_r``, ``v_p``, ``v_f``
``W^{pr}, W^{ar}, W^{fr}``    learned read-outs  ``W_pr``, ``W_ar``, ``W_fr``
``W^{rr}, W^{rp}, W^{ra}``    fixed weights      ``W_rr``, ``W_rp``, ``W_ra``
``P^p, P^a, P^f``             RLS matrices       ``P_p``, ``P_a``, ``P_f``
============================  =================  =================================

One tick (DESIGN.md): the plant shows ``y[k]``, the reference is ``r[k]``, :meth:`IDRNN.step`
runs one pass of the algorithm's main loop and returns ``u[k]``, which drives the plant to
``y[k+1]``.  The pass, with Algorithm 2's line numbers (Algorithm 3's in brackets):

- line 8 [8]: motor target ``y_m = M^+ (r - W ((1 - l tau) v_r + tau (W_rr s(v_r) + W_rp v_p)))``
  divided by ``tau`` (the derivation after equation (4); Algorithm 2 as printed omits it,
  ``motor_target="printed"``), with ``M = W W_ra`` and ``W`` the controlled rows of ``W_pr``
  [``W_fr``]; with ``innovation = beta > 0`` (Algorithm 2 only) ``r`` is replaced by
  ``r - beta (y[k] - W v_r[k])``, the perception's one-step prediction error fed back;
- line 9 [9]: ``P_a, W_ar <- RLS_STEP(P_a, W_ar, y_m, v_r, mu_a, lambda_a)``, then ``P_a``
  scaled down to the trace ``p_a_trace_max`` where it is above (not in the paper);
- line 11 [11]: ``v_r <- (1 - l tau) v_r + tau W_r (v_p, s(v_r), v_a)``, with the action of the
  previous tick (not recomputed after motor learning: PAPER-NOTES item 5);
- line 13 [14]: ``P_p, W_pr <- RLS_STEP(P_p, W_pr, y, v_r, mu_p, lambda_p)``;
- [15]: ``P_f, W_fr <- RLS_STEP(P_f, W_fr, y, v_r[k - delay], mu_f, lambda_f)`` (skipped while
  ``k < delay``: no observation exists yet);
- line 15 [17]: ``v_p <- (1 - alpha) W_pr v_r + alpha y``;
- [18]: ``v_f <- W_fr v_r`` (printed ``W_f v_f``, a typo: PAPER-NOTES item 11);
- line 16 [19]: ``v_a <- W_ar v_r``, clipped to the action range (the motor target too) and to
  ``du_max`` of the previous action; the range starts at ``u_start`` about the centre and
  widens, up to ``[u_min, u_max]``, where the action holds one of its limits (``widen_after``).

``W_fr v_r[k]`` predicts ``y[k + delay]``, so the delayed form makes ``y[k + delay]`` follow the
``r`` it is given: with ``preview = delay`` (the default), ``simulate`` gives it
``r[k + delay]`` and ``y`` tracks ``r`` without lag.

With ``dead_time = D > 0`` (Algorithm 2 through the plant's dead time; not in the paper) lines
11, 13 and 15 run on the state's reservoir with the action the plant acts on now, ``u[k-1-D]``,
and lines 8-9 and 16 on a copy rolled on through the dead time with the actions on their way
(:meth:`IDRNN._activity`), fed ``r[k + D]``.

Why runs fail (issue 3; ``ideomotor-ctrl reproduce quality`` writes the evidence under
``comparisons/quality/``): Algorithm 2 is a learned one-step inverse, and its tracking error is
its perception's prediction error.  The draws of the random networks it fails on are mostly
those whose output is least predictable from its own input-output history, a property of the
draw (``diagnosis.md``: the exact one-step inverse with the full state tracks them), and
mostly those the exact inverse tracks only with an action more than a tenth unlike the
target's sine (:func:`~ideomotor_ctrl.experiments.oracles.off_target_share` above 0.1): a
motion of the plant's own that the action must cancel and the output, held on the target,
hides; a few
draws have a one-step gain ``|c'b|`` so small that even the exact inverse needs ``|u|`` near
100, beyond the default's starting range (``u_start``), which therefore widens where the
action holds a limit (``widen_after``).  Most failing runs settle on a steady error of 0.01 to 0.1
with small actions; ``M`` does not change sign after the warm-up.  On ``rnn-diverging`` a few
burst instead: the plant integrates, its hidden state drifts while ``y`` tracks, and when a
component crosses the knee of ``tanh`` the plant changes under the learned model; the output
leaves the target for a few hundred ticks and comes back (``diagnosis.md``, the failing draws
run on).  The delayed form's tracking error is its future read-out's error in the same way,
but it fails differently on ``rnn-delayed``: the exact inverse through the dead time tracks
every draw within the same action limits and the failing draws are no harder to predict 55
ticks ahead than the others; in the failing runs ``M = W_fr W_ra`` keeps wandering, the
future read-out chasing a loop that never settles (``diagnosis.md``, the delayed section),
and the error depends strongly on ``mu_f`` (``ablation.md``).  The failures follow the plant draw
(other reservoirs mostly fail on the same draws), and in a failing run not even the best linear
read-out fitted in hindsight predicts ``y`` 55 ticks ahead from the run's reservoir states,
with or without the dead-time pipeline of actions: the loop has left the regime where the
output follows the target, and no setting tried brought it back (``attempts.md``).  Which
draws those are is mostly the plant's and the target's doing: on about two in five draws,
along the exact inverse's tracking run, a state error grows while an action is on its way
to the output (:func:`~ideomotor_ctrl.experiments.oracles.dead_time_growth` above 1), and
the delayed IDRNN, predicting through the dead time from what it has learned, tracks few of
them (``diagnosis.md``, the test draws by dead-time growth).
The diagnostics that show this are the ``diagnostics`` option.

The readings of the paper's ambiguities and the remedies are options; the two presets and the
measurements behind the default are in :mod:`ideomotor_ctrl.controllers.presets`.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .. import rls
from ..reservoir import SCALES, Reservoir
from ..state import StateVector
from ..validation import check_array, check_choice, check_int, check_real
from .base import (
    ControllerFault,
    StatefulController,
    declared_dead_time,
    normalised_limits,
    warn_if_short_of_dead_time,
)
from .presets import PRESETS, resolve, through_dead_time

MOTOR_TARGETS = ("derivation", "printed")
WIDEN_FACTOR = 2.0  # a widened limit doubles its distance from the range's centre (widen_after)


def _smallest_gain(M: np.ndarray) -> float:
    """Smallest singular value of ``M`` (``|m|`` for one action and one output)."""
    if M.size == 1:
        return abs(float(M[0, 0]))
    return float(np.linalg.svd(M, compute_uv=False).min())


def _schedule(value) -> tuple[float, int] | None:
    """``forgetting_schedule`` checked: ``None`` or ``(final, ticks)``."""
    if value is None:
        return None
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise ValueError(f"forgetting_schedule={value!r} must be None or (final, ticks)")
    return (check_real("forgetting_schedule[0]", value[0], low=0.0, high=1.0, low_open=True),
            check_int("forgetting_schedule[1]", value[1], low=1))


class IDRNN(StatefulController):
    """Ideomotor recurrent neural network controller (paper, Algorithms 2 and 3).

    Every parameter defaults to the chosen ``preset``; any given value overrides it.

    Parameters
    ----------
    delay : int
        ``delta`` of Algorithm 3; 0 gives Algorithm 2 (instantaneous).  The horizon the future
        read-out predicts, about the plant's dead time: on ``rnn-delayed`` (``b u[k-50]``;
        the action line 8 fits, ``u[k-1]``, first shows in ``y[k + 50]``) the horizon mattered
        little near it.  49, 50, 51 and the paper's 55 left 0.49, 0.47, 0.50 and 0.40 of 70
        tuning draws below 0.05 (``attempts.md``), 50, 51 and 55 left 0.44, 0.47 and 0.42 of
        200 more (``selection.md``, the last section), and on the test draws 51 left 0.48,
        55 0.46 (``bars.md``).  At 49 the output predicted does not depend on the action
        fitted, so the motor gain inverted there is a correlation of the closed loop, not the
        action's effect, and it tracks as many draws.
    dead_time : int
        ``D >= 0``: the plant's dead time, the ticks it holds an action before acting on it
        (an :class:`~ideomotor_ctrl.plants.InputDelay` of ``D``: ``u[k]`` first shows in
        ``y[k + D + 1]``).  ``D > 0`` runs Algorithm 2 on the plant without its dead time, as
        a Smith predictor does with a model: the state's reservoir takes the action the
        plant acts on now, ``u[k-1-D]``, and its perception learns ``y[k]`` as in Algorithm 2;
        each tick a copy of it is rolled on ``D - 1`` ticks (line 11) with the actions on
        their way (kept in the state, ``pipeline``) and the perception's own predictions as
        stimuli, and motor learning (lines 8-9) and the action (line 16) run from that copy,
        with the reference ``r[k + D]`` (``preview``).  Algorithm 3's future read-out has to
        recall the actions on their way from the reservoir's fading memory instead; here they
        are exact.  The default's perception takes its own prediction for the stimuli
        (``alpha = 0``) and forgets 10x slower (``lambda_p = 0.999``), as it is rolled, and
        its reservoir, driven by the actions alone, takes them 10x harder (``gamma = 3``), so
        that it works in its nonlinear range
        (:data:`~ideomotor_ctrl.controllers.presets.BY_ALGORITHM`).  On 70 rnn-delayed tuning
        draws 0.79 ended below 0.05, against 0.40 with Algorithm 3 (``selection.md``, the
        dead time rows; 0.67 at Algorithm 2's ``gamma = 0.3``), on 200 more 0.76 against 0.42,
        and on the 100 test draws 0.73 against 0.46 (``bars.md``; issue 3's bar is 0.70): it
        tracks 58 of the 61 test draws that do not grow a state error over the dead time and
        15 of the 39 that do
        (:func:`~ideomotor_ctrl.experiments.oracles.dead_time_growth` above 1), where its
        prediction, run open loop through the dead time, must be that much closer.  It needs
        the dead time to the tick: with ``D`` one tick short or long of the plant's it
        tracked 0 and 2 of the 70 (at ``gamma = 0.3``; :meth:`for_plant` warns).  Needs
        ``delay = 0`` and ``horizon = 0``; O(D n_r^2) a tick.  0: off (the default, and
        :meth:`for_plant`'s where the plant declares no dead time).
    preset : {"default", "paper-literal"}
        Parameter set (:mod:`~ideomotor_ctrl.controllers.presets`).
    seed : int, SeedSequence or Generator, optional
        Fixes the random weights and the babbling sequence.
    n_y, n_u : int
        Numbers of measured outputs (``n_p``) and actions (``n_a``).
    controlled : sequence of int, optional
        Indices of the outputs that follow the reference (``q`` of them; default all).
    n_r : int
        Reservoir size.
    sigma, kappa, gamma : float
        Stds of ``W_rr``, ``W_rp``, ``W_ra`` (``W_rr``'s divided by ``sqrt(n_r)`` when
        ``reservoir_scale="sqrt_n"``).  ``None`` (the default preset's three, and its
        ``tau``): the value for Algorithm 2, Algorithm 3 or Algorithm 2 through a dead time
        (:data:`~ideomotor_ctrl.controllers.presets.BY_ALGORITHM`).
    leak, tau, bias : float
        ``l``, ``tau`` and the offset of ``s(x) = tanh(x + bias)``.
    alpha : float
        Weight of the stimuli in the perception, in ``[0, 1]``.
    eta : float
        ``P_p, P_a, P_f <- eta I`` at start.
    lambda_p, lambda_a, lambda_f : float
        Forgetting factors in ``(0, 1]`` (``lambda_f=None``: ``lambda_p``).
    mu_p, mu_a, mu_f : float
        Non-fading regularisation, ``>= 0`` (``mu_f=None``: ``mu_p``).
    p_a_trace_max : float
        ``> 0`` (``inf``: off): after each motor-learning step (line 9) a ``P_a`` whose trace
        exceeds it is scaled down to it (bounded-gain RLS, ``trace_max`` of
        :func:`~ideomotor_ctrl.rls.rls_step`).  With ``lambda_a = 0.9`` and a tiny ``mu_a``
        ``P_a`` winds up to a trace near ``n_r (1 - lambda_a) / mu_a`` (1e11 in the default)
        while the loop tracks and excites few directions; the first excitation along one of
        them then moves ``W_ar`` far, and the action bursts to its limits for a hundred ticks
        or more before the run recovers.  The default's 1e10 removed those bursts on the
        tuning draws of rnn-converging and rnn-oscillatory, for one draw fewer below 0.01 on
        each, and left the delayed plants within their spread (``selection.md``, the trace
        cap rows); the diagnostic signal ``p_a_trace`` shows it at work.
    reservoir_scale : {"sqrt_n", "literal"}
        PAPER-NOTES item 1.
    motor_target : {"derivation", "printed"}
        PAPER-NOTES item 2.
    regularizer : {"safe", "first-order", "exact"}
        Line 1 of Algorithm 1 (:mod:`ideomotor_ctrl.rls`).
    forgetting : {"exponential", "directional"}
        Line 2 of Algorithm 1 for the three RLS read-outs (:func:`~ideomotor_ctrl.rls.rls_step`):
        the paper's exponential forgetting, or directional forgetting, which stops ``P``
        winding up in the directions the closed loop no longer excites (on rnn-diverging it
        does, to 1e8 before a burst).  Measured worse (ablation.md): the local model must
        forget stale information in every direction.
    forgetting_schedule : (float, int), optional
        Scheduled forgetting, ``(final, ticks)``: after the warm-up the forgetting factors of
        the perception and future read-outs (``lambda_p``, ``lambda_f``) each rise linearly
        to ``final`` in ``(0, 1]`` over ``ticks >= 1`` ticks, then stay: the predictor
        forgets fast while the loop is being found and averages over more ticks once it has
        settled, so a read-out estimated from about ``1 / (1 - lambda)`` ticks of data is less
        noisy at the end.  ``None`` (default): constant factors.  Measured with ``(0.999,
        2000)``, not better: 0.41 of 70 rnn-delayed tuning draws below 0.05 against the
        default's 0.40 (a constant ``lambda_f = 0.999`` left 0.31, ``attempts.md``); on the
        first 30 test draws 0.37 against 0.50 there, and a few draws fewer below 0.01 on the
        other plants (``ablation.md``): the closed loop keeps changing, and a longer memory
        keeps what the loop no longer does.
    symmetrize : bool
        Keep ``P`` symmetric (PAPER-NOTES item 3).
    pr_init_std : float
        Std of the initial ``W_pr`` (Algorithm 2) or ``W_fr`` (Algorithm 3); ``N(0, *)`` in the
        paper.
    u_min, u_max : float or array_like
        The actuator's limits (normalised units): the action and the motor target never leave
        them (default none; :meth:`for_plant` takes a plant's).
    u_start : float or array_like
        ``> 0``: the action range starts at ``c +- u_start`` within ``[u_min, u_max]``, ``c``
        the centre of ``[u_min, u_max]`` (0 where a limit is infinite); ``inf``: ``[u_min,
        u_max]`` from the start.  A cautious range for a plant the controller knows nothing
        of: the default's is 10, which bounds the bursts of Algorithm 2 behind a lagging
        sensor (its actions then alternate between the limits; with ``|u| <= 100`` they do
        not recover from a step disturbance, ``selection.md``, robustness).
    widen_after : int
        ``N >= 0``: once the action has held one limit of the range for ``N`` ticks (after the
        warm-up) since it last held the other one, or since that limit last widened, the
        limit doubles its distance from ``c``, up to ``u_min`` or ``u_max``; 0: the range
        stays.  A draw with a tiny one-step gain ``|c'b|`` needs actions near 100, and its
        action sits at one limit while the output runs away (``diagnosis.md``, tiny one-step
        gain: the exact inverse fails within 10 and tracks within 100); the bursts behind a
        lag alternate between both limits and never widen the range.  ``N = 50`` in the
        default: no runaway on the 22 tiny-gain tuning draws, against 10 with the range fixed
        at 10 and 2 with it fixed at 100 (``diagnosis.md``).  :attr:`action_range` is the
        range in use.
    du_max : float or array_like
        Rate limit ``|u[k] - u[k-1]| <= du_max`` (normalised units per tick, ``> 0``; ``inf``:
        none), an actuator's slew limit, on the action only: the motor target of line 8 is
        clipped to the action range alone (clipping it to ``u[k-1] +- du_max`` as well lost
        most of the robustness below).  The babbling of the warm-up is not limited.  Behind a
        lagging sensor a wide range lets Algorithm 2's actions alternate between the limits;
        the rate limit stops that (``selection.md``, robustness).  Not in the default: with
        ``|u| <= 100`` one rnn-diverging tuning draw runs away, and on Algorithm 3 the rate
        that helps depends on the plant's scale (``selection.md``, the ``du_max`` rows).
    innovation : float
        ``beta`` in ``[0, 1]``, Algorithm 2 only (ignored by Algorithm 3): the motor target of
        line 8 aims at ``r - beta (y[k] - yhat[k])`` instead of ``r``, where ``y[k] - yhat[k]``
        is the perception's error on the tick's measurement (``yhat[k] = W v_r[k]``, the
        prediction made with the action actually applied).  With ``beta = 1`` the target is
        the applied action plus ``M^+ (r - y[k]) / tau``: it relies on the read-out only for the
        gain ``M``, not for the rest of the prediction.  This is the disturbance estimate of
        internal-model control and of NEPSAC's ``n[k]`` (the model's error, assumed to persist
        one tick), so a model error the RLS has not yet learned is corrected by feedback.
        0: line 8 as printed.
    warmup : int
        Ticks of motor learning off with AR(1) babbling actions.
    babble_amplitude, babble_coefficient : float
        Stationary std and coefficient of the AR(1) babbling.
    inverse_damping : float
        ``eps >= 0`` in the damped inverse ``M' (M M' + eps I)^-1`` (0: the pseudo-inverse).
    preview : int, optional
        Ticks of reference preview asked of ``simulate`` (``None``: ``delay``).
    explore_amplitude, explore_ticks : float, int
        After the warm-up, AR(1) noise (the babbling's coefficient) of stationary std
        ``explore_amplitude``, decaying linearly to 0 over ``explore_ticks``, is added to the
        action: the perception keeps being excited while motor learning starts (0: off).
    motor_gate : float
        ``g >= 0``: motor learning (lines 8-9) is skipped on ticks where the smallest singular
        value of ``M`` is below ``g`` (0: never).  Where ``M`` crosses zero its inverse spikes
        and the motor target is a clipped extreme (PAPER-NOTES item 12); the gate keeps such
        targets out of ``W_ar``.
    p_reset : bool
        True (default): an RLS step that would make ``P`` indefinite (denominator
        ``lambda + y'Py <= 0``, a failed Cholesky) resets that ``P`` to ``eta I`` and skips the
        step (``W`` kept; ``p_resets`` counts them), the classical RLS safeguard (covariance
        resetting, Goodwin and Sin 1984).  False: such a step raises :class:`ControllerFault`.
        It happens where ``mu`` is tiny and a saturated reservoir stops exciting most
        directions, so ``P`` grows toward ``(1 - lambda) / mu`` until float64 loses its
        definiteness; a run that never gets there is the same either way.  Measured on the
        one run that ended early on 100 ``rnn-diverging`` test seeds with ``False`` (seed 44, a
        one-step gain ``c'b = 0.0088``): a negative denominator at tick 1541; with the reset it
        runs to the end, but its output runs away (error near 1e3), as the exact one-step
        inverse's does within ``|u| <= 10``: the tables count such a run as diverged
        (:func:`~ideomotor_ctrl.metrics.running_away`).
    horizon : int
        With ``delay=0``: ``h >= 1`` runs Algorithm 3 with ``delta = h`` (its future read-out
        ``W_fr`` predicts ``y[k + h]``; the motor target asks that of the action, with the
        reference previewed ``h`` ticks); 0 (default) runs Algorithm 2.  Algorithm 2 inverts
        the plant one tick ahead, so a draw with a small one-step gain ``|c'b|`` needs huge
        actions; over ``h`` ticks the gain is the plant's ``h``-step response, mostly larger.
        Ignored when ``delay > 0``.  ``lookahead`` is the ``delta`` in use.
    regularize_every : int
        ``K >= 1``: line 1 of Algorithm 1 (``P <- P - mu P^2``, O(n_r^3)) is carried out every
        ``K``-th tick with ``K mu`` and skipped in between (``mu = 0``: the O(n_r^2) rank-one
        update alone).  To first order in ``mu`` the same regularisation per ``K`` ticks; with
        the default's ``mu = 1e-10`` the term only bounds ``P`` in directions the data do not
        excite, and ``K = 10`` made runs several times faster with the same errors
        (``comparisons/quality``).
    diagnostics : int
        0 (default): off.  ``N >= 1``: :meth:`signals` also gives the motor gain, the raw
        action, the action range in use, the reservoir state, traces and conditioning of
        ``P`` (the exact condition number every ``N`` ticks), for
        ``simulate(..., record=...)``.
    learn : bool
        False gives the frozen form: weights fixed, state = network activity only.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> ctrl = ic.IDRNN(seed=0)
    >>> run = ic.simulate(ic.plants.make("rnn-converging", seed=1), ctrl,
    ...                   ic.targets.sine(period=100), steps=300)
    >>> run.status
    'finished'
    """

    def __init__(self, *, delay: int = 0, preset: str = "default", seed=None, n_y: int = 1,
                 n_u: int = 1, controlled=None, learn: bool = True, **params):
        check_choice("preset", preset, list(PRESETS))
        unknown = set(params) - set(PRESETS[preset])
        if unknown:
            raise TypeError(f"IDRNN got unknown parameters {sorted(unknown)}: "
                            f"allowed {sorted(PRESETS[preset])}")
        horizon = check_int("horizon", (PRESETS[preset] | params)["horizon"], low=0)
        p = resolve(params, delay=delay, preset=preset)
        self.preset = preset
        self.seed = seed
        self.learn = bool(learn)
        self.delay = check_int("delay", delay, low=0)
        self.n_y = check_int("n_y", n_y, low=1)
        self.n_u = check_int("n_u", n_u, low=1)
        ctl = list(range(self.n_y)) if controlled is None else [int(i) for i in controlled]
        if not ctl or len(set(ctl)) != len(ctl) or min(ctl) < 0 or max(ctl) >= self.n_y:
            raise ValueError(f"controlled={controlled!r} must be distinct indices in "
                             f"[0, {self.n_y - 1}]")
        self.controlled = np.array(ctl)
        self.n_r = check_int("n_r", p["n_r"], low=1)
        self.sigma = check_real("sigma", p["sigma"], low=0.0)
        self.kappa = check_real("kappa", p["kappa"], low=0.0)
        self.gamma = check_real("gamma", p["gamma"], low=0.0)
        self.alpha = check_real("alpha", p["alpha"], low=0.0, high=1.0)
        self.eta = check_real("eta", p["eta"], low=0.0, low_open=True)
        self.lambda_p = check_real("lambda_p", p["lambda_p"], low=0.0, high=1.0, low_open=True)
        self.lambda_a = check_real("lambda_a", p["lambda_a"], low=0.0, high=1.0, low_open=True)
        lam_f = self.lambda_p if p["lambda_f"] is None else p["lambda_f"]
        self.lambda_f = check_real("lambda_f", lam_f, low=0.0, high=1.0, low_open=True)
        self.forgetting_schedule = _schedule(p["forgetting_schedule"])
        self.mu_p = check_real("mu_p", p["mu_p"], low=0.0)
        self.mu_a = check_real("mu_a", p["mu_a"], low=0.0)
        self.mu_f = check_real("mu_f", self.mu_p if p["mu_f"] is None else p["mu_f"], low=0.0)
        self.p_a_trace_max = check_real("p_a_trace_max", p["p_a_trace_max"], low=0.0,
                                        low_open=True, allow_inf=True)
        self.reservoir_scale = check_choice("reservoir_scale", p["reservoir_scale"], SCALES)
        self.motor_target = check_choice("motor_target", p["motor_target"], MOTOR_TARGETS)
        self.regularizer = check_choice("regularizer", p["regularizer"], rls.REGULARIZERS)
        self.forgetting = check_choice("forgetting", p["forgetting"], rls.FORGETTINGS)
        self.symmetrize = bool(p["symmetrize"])
        self.pr_init_std = check_real("pr_init_std", p["pr_init_std"], low=0.0)
        self.horizon = horizon
        self.lookahead = self.delay or self.horizon
        self.dead_time = check_int("dead_time", p["dead_time"], low=0)
        if self.dead_time and self.lookahead:
            raise ValueError(f"dead_time={self.dead_time} runs Algorithm 2 through the plant's "
                             f"dead time: it needs delay=0 and horizon=0, got delay="
                             f"{self.delay}, horizon={self.horizon}")
        self.u_min = check_array("u_min", np.broadcast_to(p["u_min"], (self.n_u,)), allow_inf=True)
        self.u_max = check_array("u_max", np.broadcast_to(p["u_max"], (self.n_u,)), allow_inf=True)
        if np.any(self.u_min >= self.u_max):
            raise ValueError(f"u_min={self.u_min} must be below u_max={self.u_max}")
        self.u_start = check_array("u_start", np.broadcast_to(p["u_start"], (self.n_u,)),
                                   allow_inf=True)
        if np.any(self.u_start <= 0.0):
            raise ValueError(f"u_start={self.u_start} must be > 0 (inf: start at [u_min, u_max])")
        self.widen_after = check_int("widen_after", p["widen_after"], low=0)
        finite = np.isfinite(self.u_min) & np.isfinite(self.u_max)
        self._centre = 0.5 * (np.where(finite, self.u_min, 0.0) + np.where(finite, self.u_max, 0.0))
        self._start = (np.maximum(self._centre - self.u_start, self.u_min),
                       np.minimum(self._centre + self.u_start, self.u_max))
        narrower = bool(np.any((self._start[0] > self.u_min) | (self._start[1] < self.u_max)))
        self._widening = self.learn and self.widen_after > 0 and narrower
        self.du_max = check_array("du_max", np.broadcast_to(p["du_max"], (self.n_u,)),
                                  allow_inf=True)
        if np.any(self.du_max <= 0.0):
            raise ValueError(f"du_max={self.du_max} must be > 0 (inf: no rate limit)")
        self._rate_limited = bool(np.isfinite(self.du_max).any())
        self.innovation = check_real("innovation", p["innovation"], low=0.0, high=1.0)
        self.warmup = check_int("warmup", p["warmup"], low=0)
        self.babble_amplitude = check_real("babble_amplitude", p["babble_amplitude"], low=0.0)
        self.babble_coefficient = check_real("babble_coefficient", p["babble_coefficient"],
                                             low=0.0, high=1.0, high_open=True)
        self.inverse_damping = check_real("inverse_damping", p["inverse_damping"], low=0.0)
        self.explore_amplitude = check_real("explore_amplitude", p["explore_amplitude"],
                                            low=0.0)
        self.explore_ticks = check_int("explore_ticks", p["explore_ticks"], low=0)
        self.motor_gate = check_real("motor_gate", p["motor_gate"], low=0.0)
        self.p_reset = bool(p["p_reset"])
        self.p_resets = 0
        self.regularize_every = check_int("regularize_every", p["regularize_every"], low=1)
        self.diagnostics = check_int("diagnostics", p["diagnostics"], low=0)
        preview = self.lookahead + self.dead_time if p["preview"] is None else p["preview"]
        self.preview = check_int("preview", preview, low=0)
        self.params = {k: getattr(self, k) if hasattr(self, k) else p[k] for k in p}

        rng = np.random.default_rng(seed)
        self.reservoir = Reservoir.random(
            self.n_r, [self.n_y, self.n_u], input_std=[self.kappa, self.gamma],
            sigma=self.sigma, scale=self.reservoir_scale, seed=rng, leak=p["leak"],
            tau=p["tau"], bias=p["bias"])
        self.W_rr = self.reservoir.W_rr
        self.W_rp = self.reservoir.W_in[:, : self.n_y]
        self.W_ra = np.ascontiguousarray(self.reservoir.W_in[:, self.n_y :])
        q = self.controlled.size
        self._readout0 = rng.normal(0.0, self.pr_init_std, (q if self.lookahead else self.n_y,
                                                            self.n_r))
        self._babble = self._babble_sequence(rng)
        self._explore = self._explore_sequence(rng)
        self.state = StateVector(self._layout())
        self._work = rls.RLSWorkspace(self.n_r)
        self._h = np.empty(self.n_r)
        self._v_new = np.empty(self.n_r)
        self._signals: dict[str, np.ndarray] = {}
        self._cond = math.nan
        self.signal_units = {"prediction": "y", "perception": "y", "future": "y",
                             "motor_target": "u"}
        self.reset()

    @classmethod
    def for_plant(cls, plant, **params) -> IDRNN:
        """An IDRNN sized for ``plant`` whose actuator limits ``u_min``, ``u_max`` are the
        plant's, in the plant's normalised units (none where the plant has none).  Where the
        plant declares a dead time (``plant.delay``, :class:`~ideomotor_ctrl.plants.InputDelay`)
        and none of ``delay``, ``horizon`` and ``dead_time`` is given, the default preset runs
        Algorithm 2 through it (``dead_time = plant.delay``).  That is Algorithm 2 on the
        plant without its dead time, so it fails where Algorithm 2 fails on that plant: the
        linear oscillator, which the paper controls with Algorithm 3 and ``delta = 20``,
        behind an input delay too; give ``delay`` = that ``delta`` + the dead time there.

        Warns
        -----
        UserWarning
            When ``plant`` delays its input past the output the IDRNN predicts: ``delay`` (or
            ``horizon``) below that dead time, so the output motor learning drives to the
            target does not depend on the action it learns (Algorithm 2, the paper's "fails
            at controlling delayed systems"); or ``dead_time`` not the plant's.

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> ctrl = IDRNN.for_plant(ic.plants.make("heating-tank"), delay=20, seed=0)
        >>> [a.tolist() for a in ctrl.action_range]
        [[-1.0], [1.0]]
        """
        lo, hi = normalised_limits(plant)
        params.setdefault("u_min", lo)
        params.setdefault("u_max", hi)
        dead = declared_dead_time(plant)
        if through_dead_time(params, dead, params.get("preset", "default")):
            params["dead_time"] = dead
        ctrl = cls(n_y=plant.n_y, n_u=plant.n_u, **params)
        if not ctrl.dead_time:
            warn_if_short_of_dead_time("IDRNN.for_plant", plant, ctrl.lookahead, 1)
        elif dead and ctrl.dead_time != dead:
            warnings.warn(f"IDRNN.for_plant: dead_time={ctrl.dead_time} on {plant.name}, whose "
                          f"input is delayed {dead} ticks: Algorithm 2 through the dead time "
                          f"needs the plant's to the tick (one tick off either way, it tracked "
                          f"2 of 70 rnn-delayed tuning draws at most); pass dead_time={dead}",
                          UserWarning, stacklevel=2)
        return ctrl

    # --- set-up -----------------------------------------------------------------------------
    def _layout(self) -> dict[str, tuple[int, ...]]:
        n, q = self.n_r, self.controlled.size
        layout = {"v_r": (n,), "v_p": (self.n_y,), "v_a": (self.n_u,)}
        if self.dead_time:  # the actions on their way, u[k-1-D] .. u[k-2] (v_a is u[k-1])
            layout["pipeline"] = (self.dead_time, self.n_u)
        weights = {"W_pr": (self.n_y, n), "W_ar": (self.n_u, n)}
        if self.lookahead:
            weights["W_fr"] = (q, n)
        if not self.learn:
            return layout
        layout |= {"tick": ()} | weights | {"P_p": (n, n), "P_a": (n, n)}
        if self.lookahead:
            layout |= {"P_f": (n, n), "history": (self.lookahead + 1, n)}
        if self._widening:  # the range in use, and ticks held at each limit
            layout |= {"u_low": (self.n_u,), "u_high": (self.n_u,), "u_held": (2, self.n_u)}
        return layout

    def _babble_sequence(self, rng) -> np.ndarray:
        """AR(1) babbling of the warm-up, drawn once: a pure function of seed and tick."""
        c, amp = self.babble_coefficient, self.babble_amplitude
        w = rng.normal(0.0, amp * math.sqrt(1.0 - c * c), (self.warmup, self.n_u))
        seq = np.empty_like(w)
        prev = rng.normal(0.0, amp, self.n_u) if self.warmup else None
        for k in range(self.warmup):
            prev = c * prev + w[k]
            seq[k] = prev
        return np.clip(seq, self._start[0], self._start[1])

    def _explore_sequence(self, rng) -> np.ndarray:
        """AR(1) exploration after the warm-up, amplitude decaying linearly to 0 (drawn once;
        nothing is drawn when off, so the other draws do not change)."""
        n = self.explore_ticks if self.explore_amplitude > 0 else 0
        if n == 0:
            return np.zeros((0, self.n_u))
        c = self.babble_coefficient
        w = rng.normal(0.0, math.sqrt(1.0 - c * c), (n, self.n_u))
        seq, prev = np.empty_like(w), rng.normal(0.0, 1.0, self.n_u)
        for k in range(n):
            prev = c * prev + w[k]
            seq[k] = prev
        return seq * (self.explore_amplitude * (1.0 - np.arange(n) / n))[:, None]

    def reset(self) -> None:
        """Back to the initial state of Algorithm 2 (3): activity 0, ``W_ar`` 0, ``P = eta I``."""
        s = self.state
        s.flat[...] = 0.0
        if not self.learn:
            return
        if self.lookahead:
            s.W_fr[...] = self._readout0
        else:
            s.W_pr[...] = self._readout0
        for name in ("P_p", "P_a") + (("P_f",) if self.lookahead else ()):
            np.fill_diagonal(getattr(s, name), self.eta)
        if self._widening:
            s.u_low[...], s.u_high[...] = self._start

    # --- the algorithm ----------------------------------------------------------------------
    @property
    def _weights(self) -> StateVector:
        return self.state if self.learn else self._frozen_weights

    @property
    def tick(self) -> int:
        """Number of ticks run since the last reset (0 for the frozen form, which has no clock)."""
        return int(self.state.get("tick")) if self.learn else 0

    def _readout(self) -> np.ndarray:
        """The read-out whose output motor learning drives to ``r``: ``W_pr|`` or ``W_fr``."""
        w = self._weights
        return w.W_fr if self.lookahead else w.W_pr[self.controlled]

    def _motor(self, y: np.ndarray, r: np.ndarray, tick: int, v_r: np.ndarray,
               v_p: np.ndarray, error: np.ndarray | None = None):
        """Algorithm 2 line 8 and the RLS gain of line 9 (pure, O(n_r^2)) at ``tick`` from the
        activity ``v_r, v_p`` (the state's, or rolled through the dead time), with the
        measurement ``y[k]`` for the ``innovation`` feedback (``error``: the perception's
        error on it, when given).

        Returns the drive ``W_rr s(v_r) + W_rp v_p``, the motor target, and the RLS gain
        (:class:`~ideomotor_ctrl.rls.Gain`); both ``None`` when motor learning is off.
        """
        s = self.state
        h = self.reservoir.drive(v_r, v_p, self.W_rp, out=self._h)
        if not self.learn or tick < self.warmup:
            return h, None, None
        W = self._readout()
        M = np.dot(W, self.W_ra)
        if self.motor_gate and _smallest_gain(M) < self.motor_gate:
            return h, None, None
        base = np.dot(W, self.reservoir.advance(v_r, h, out=self._v_new))
        resid = r - base
        if self.innovation and not self.lookahead:  # r - beta (y[k] - yhat[k])
            if error is None:
                error = y[self.controlled] - (base + self.reservoir.tau * np.dot(M, s.v_a))
            resid -= self.innovation * error
        if self.motor_target == "derivation":
            resid /= self.reservoir.tau
        target = self._limit(np.dot(self._inverse(M), resid))
        try:
            k = rls.gain(s.P_a, v_r, self._mu(self.mu_a, tick), self.lambda_a,
                         self.regularizer, self._work)
        except rls.NumericalFault:
            if not self.p_reset:
                raise
            return h, None, "reset"
        if self.p_reset and not (k.denom > 0.0 and math.isfinite(k.denom)):
            return h, None, "reset"  # P_a lost definiteness: no motor step, P_a reset
        return h, target, k

    def _activity(self, y: np.ndarray):
        """The activity ``v_r, v_p`` lines 8-9 and 11 run from, the perception's error on
        ``y[k]`` for the innovation, and (``dead_time > 0``) the reservoir of tick ``k`` and its
        prediction of ``y[k]``, line 13's ``v_r`` and error; the state's own ``v_r, v_p`` and
        ``None`` without a dead time.  Pure; O(D n_r^2) with ``dead_time = D``.

        Through the dead time: line 11 on the state's reservoir with the action the plant
        acts on now, ``u[k-1-D]`` (the oldest in the pipeline), so that reservoir sees what the
        plant sees, then line 15 with ``y[k]``; from there line 11 again ``D - 1`` times with
        the actions on their way, ``u[k-D] .. u[k-2]``, and the perception's own prediction for
        ``v_p``: the activity of tick ``k + D - 1``, from which the action ``u[k-1]`` gives the
        prediction of ``y[k + D]``.  The read-out is the one before it learns ``y[k]``.
        """
        s = self.state
        if not self.dead_time:
            return s.v_r, s.v_p, None, None, None
        res, W_pr, n = self.reservoir, self._weights.W_pr, self.n_y
        inputs = np.empty(n + self.n_u)
        inputs[:n], inputs[n:] = s.v_p, s.pipeline[0]
        v_now = res.step(s.v_r, inputs)  # line 11, with the action the plant acts on now
        prediction = np.dot(W_pr, v_now)
        self._perception(prediction, y, out=inputs[:n])  # line 15
        v, v_p = v_now.copy(), inputs[:n]  # v_p: a view, the stimuli of each rolled tick
        for u in s.pipeline[1:]:  # line 11 with the actions on their way, v_p predicted
            inputs[n:] = u
            res.step(v, inputs, out=v)
            np.dot(W_pr, v, out=v_p)
        c = self.controlled
        return v, v_p.copy(), y[c] - prediction[c], v_now, prediction

    def _perception(self, prediction: np.ndarray, y: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Line 15 [17]: ``v_p = (1 - alpha) W_pr v_r + alpha y`` from the prediction
        ``W_pr v_r``, into ``out`` (which may be ``prediction``)."""
        np.multiply(prediction, 1.0 - self.alpha, out=out)
        out += self.alpha * y
        return out

    def _reset_p(self, name: str) -> None:
        """``P <- eta I`` (the ``p_reset`` remedy); counted in ``p_resets``."""
        P = getattr(self.state, name)
        P[...] = 0.0
        np.fill_diagonal(P, self.eta)
        self.p_resets += 1

    def _guarded(self, P, W, x, v, mu, lam, name) -> None:
        """One RLS step of the perception or future read-out with this tick's ``mu``; with
        ``p_reset`` a step that would lose definiteness resets ``P`` instead (``W`` is kept)."""
        try:
            rls.rls_step(P, W, x, v, mu=mu, lam=lam, regularizer=self.regularizer,
                         symmetrize=self.symmetrize, work=self._work,
                         forgetting=self.forgetting)
        except rls.NumericalFault:
            if not self.p_reset:
                raise
            self._reset_p(name)

    def _mu(self, mu: float, tick: int) -> float:
        """The regularisation at ``tick``: ``mu * K`` every ``K = regularize_every`` ticks,
        else 0."""
        K = self.regularize_every
        if K == 1:
            return mu
        return mu * K if tick % K == 0 else 0.0

    def _lambda(self, lam: float, tick: int) -> float:
        """A read-out's forgetting factor at ``tick`` (``forgetting_schedule``)."""
        if self.forgetting_schedule is None:
            return lam
        final, ticks = self.forgetting_schedule
        done = min(max((tick - self.warmup) / ticks, 0.0), 1.0)
        return lam + (final - lam) * done

    @property
    def action_range(self) -> tuple[np.ndarray, np.ndarray]:
        """The action range in use, ``(low, high)`` (copies): ``u_start`` about the centre,
        widened where the action held a limit (``widen_after``), within ``[u_min, u_max]``.

        Examples
        --------
        >>> [a.tolist() for a in IDRNN(seed=0).action_range]
        [[-10.0], [10.0]]
        """
        lo, hi = self._bounds()
        return lo.copy(), hi.copy()

    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The action range in use (views: the state's when it widens)."""
        return (self.state.u_low, self.state.u_high) if self._widening else self._start

    def _limit(self, u: np.ndarray, previous: np.ndarray | None = None) -> np.ndarray:
        """``u`` clipped in place to ``previous +- du_max`` (the action of the previous tick,
        for an action; skipped without a rate limit), then to the action range (``np.clip``
        costs 3x more per call)."""
        if previous is not None and self._rate_limited:
            np.maximum(u, previous - self.du_max, out=u)
            np.minimum(u, previous + self.du_max, out=u)
        lo, hi = self._bounds()
        np.maximum(u, lo, out=u)
        return np.minimum(u, hi, out=u)

    def _widen(self, u: np.ndarray) -> None:
        """Count the ticks the action ``u`` holds each limit of the range, and widen a limit
        held ``widen_after`` ticks since the other was last held (``u_start``,
        ``widen_after``).  A loop over the actions: a handful of them, and a float each."""
        s = self.state
        for i in range(self.n_u):
            if u[i] >= s.u_high[i]:
                side, limit, bound = 1, s.u_high, self.u_max[i]
            elif u[i] <= s.u_low[i]:
                side, limit, bound = 0, s.u_low, self.u_min[i]
            else:
                continue
            held = s.u_held[:, i]
            held[1 - side] = 0.0
            held[side] += 1.0
            if held[side] >= self.widen_after:
                c = self._centre[i]
                wider = c + WIDEN_FACTOR * (limit[i] - c)
                limit[i] = min(wider, bound) if side else max(wider, bound)
                held[side] = 0.0

    def _inverse(self, M: np.ndarray) -> np.ndarray:
        """``M^+`` (or the damped inverse ``M' (M M' + eps I)^-1``) of the ``q x n_a`` matrix."""
        eps = self.inverse_damping
        if M.size == 1:
            m = float(M[0, 0])
            d = m * m + eps
            return np.array([[m / d if d > 0.0 else 0.0]])
        if eps:
            return M.T @ np.linalg.inv(M @ M.T + eps * np.eye(M.shape[0]))
        return np.linalg.pinv(M)

    def _action(self, v_r_new: np.ndarray, W_ar: np.ndarray, tick: int,
                out: np.ndarray | None = None) -> np.ndarray:
        """Line 16: ``v_a = W_ar v_r`` clipped (the babbling during the warm-up), into ``out``
        (a new array when ``None``; it may be the state's ``v_a``, the previous action)."""
        if out is None:
            out = np.empty(self.n_u)
        if self.learn and tick < self.warmup:
            out[...] = self._babble[tick]
            return out
        previous = self.state.v_a.copy() if self._rate_limited else None
        np.dot(W_ar, v_r_new, out=out)
        out += self._explore_at(tick)
        return self._limit(out, previous)

    def _explore_at(self, tick: int):
        """The exploration added to the action after the warm-up (0 when off or over)."""
        k = tick - self.warmup
        if not self.learn or not 0 <= k < self._explore.shape[0]:
            return 0.0
        return self._explore[k]

    def output(self, y, r) -> np.ndarray:
        """The action :meth:`step` would return for ``(y, r)``, without changing the state.

        O(n_r^2): the motor-learning change of ``W_ar`` is applied to the new reservoir state
        through the RLS gain alone (DESIGN.md); python-control's output function calls this.
        """
        s = self.state
        y = np.asarray(y, dtype=float).reshape(self.n_y)
        r = np.asarray(r, dtype=float)
        tick = self.tick
        v_r, v_p, error, _, _ = self._activity(y)
        h, target, k = self._motor(y, r, tick, v_r, v_p, error)
        v_new = self.reservoir.advance(v_r, h + np.dot(self.W_ra, s.v_a))
        W_ar = self._weights.W_ar
        if target is None:
            return self._action(v_new, W_ar, tick)
        err = target - np.dot(W_ar, v_r)
        u = np.dot(W_ar, v_new)
        u += err * (float(np.dot(k.g, v_new)) / k.denom)
        u += self._explore_at(tick)
        return self._limit(u, s.v_a)

    def step(self, y, r) -> np.ndarray:
        """One pass of Algorithm 2 (3) with stimuli ``y[k]`` and target ``r``; returns ``u[k]``.

        Raises
        ------
        ControllerFault
            When ``y`` or ``r`` is not finite or an RLS step would write non-finite values; the
            learned weights are left as they were before that RLS step.
        """
        y = np.asarray(y, dtype=float).reshape(self.n_y)
        r = np.asarray(r, dtype=float).reshape(self.controlled.size)
        s, tick = self.state, self.tick
        if not (np.isfinite(y).all() and np.isfinite(r).all()):
            raise ControllerFault(f"IDRNN got a non-finite input y={y}, r={r} at tick {tick}")
        learn, lookahead = self.learn, self.lookahead
        try:
            v_r, v_p, error, v_now, prediction = self._activity(y)
            h, target, k = self._motor(y, r, tick, v_r, v_p, error)  # the gain can fault too
            if isinstance(k, str):
                self._reset_p("P_a")
            if target is not None:  # lines 8-9
                rls.rls_step(s.P_a, s.W_ar, target, v_r, mu=self._mu(self.mu_a, tick),
                             lam=self.lambda_a, regularizer=self.regularizer,
                             symmetrize=self.symmetrize, work=self._work, precomputed=k,
                             forgetting=self.forgetting, trace_max=self.p_a_trace_max)
            h += np.dot(self.W_ra, s.v_a)  # line 11, with the previous action
            W = self._weights
            if self.dead_time:  # the action's activity; the state's reservoir is tick k's
                v_act = self.reservoir.advance(v_r, h)
                s.v_r[...] = v_now
            else:
                v_act = self.reservoir.advance(s.v_r, h, out=s.v_r)
                prediction = np.dot(W.W_pr, s.v_r)
            if learn:  # line 13 [14-15]
                self._guarded(s.P_p, s.W_pr, y, s.v_r, self._mu(self.mu_p, tick),
                              self._lambda(self.lambda_p, tick), "P_p")
                if lookahead:
                    s.history[tick % (lookahead + 1)] = s.v_r
                    if tick >= lookahead:
                        past = s.history[(tick + 1) % (lookahead + 1)]
                        self._guarded(s.P_f, s.W_fr, y[self.controlled], past,
                                      self._mu(self.mu_f, tick),
                                      self._lambda(self.lambda_f, tick), "P_f")
        except rls.NumericalFault as exc:
            raise ControllerFault(f"IDRNN at tick {tick}: {exc}") from exc
        v_p = self._perception(np.dot(W.W_pr, s.v_r, out=s.v_p), y, out=s.v_p)  # line 15 [17]
        if self.dead_time:  # u[k-1] joins the actions on their way
            s.pipeline[:-1] = s.pipeline[1:]
            s.pipeline[-1] = s.v_a
        self._action(v_act, W.W_ar, tick, out=s.v_a)  # line 16 [19]
        if self._widening and tick >= self.warmup:
            self._widen(s.v_a)
        if learn:
            s.tick[()] = tick + 1
        self._signals = {"prediction": prediction, "perception": v_p}
        if lookahead:
            self._signals["future"] = np.dot(W.W_fr, s.v_r)  # [18]
        elif self.dead_time:  # the prediction of y[k + dead_time] the action was chosen on
            self._signals["future"] = np.dot(W.W_pr, v_act)
        # NaN while motor learning is off (warm-up, gate, reset), so a record keeps its shape
        self._signals["motor_target"] = (np.full(self.n_u, math.nan) if target is None
                                         else target)
        if self.diagnostics:
            self._diagnose(tick)
        return s.v_a.copy()

    def _diagnose(self, tick: int) -> None:
        """The opt-in diagnostic signals of the tick just run (:meth:`signals`)."""
        s, W = self.state, self._weights
        sig = self._signals
        sig["motor_gain"] = self.motor_gain().ravel()
        sig["action_raw"] = W.W_ar @ s.v_r
        sig["action_range"] = np.concatenate(self._bounds())
        sig["reservoir"] = s.v_r.copy()
        if not self.learn:
            return
        d = np.diagonal(s.P_a)
        sig["p_a_trace"] = np.array([d.sum()])
        sig["p_a_diag_ratio"] = np.array([d.max() / d.min() if d.min() > 0 else math.inf])
        if tick % self.diagnostics == 0:
            self._cond = float(np.linalg.cond(s.P_a))
        sig["p_a_cond"] = np.array([self._cond])
        sig["p_p_trace"] = np.array([s.P_p.trace()])

    # --- inspection, checkpoints, frozen form -----------------------------------------------
    def signals(self) -> dict[str, np.ndarray]:
        """Internal signals of the last tick: ``prediction`` (``W_pr v_r`` before learning on
        ``y[k]``), ``perception`` (``v_p``), ``future`` (``W_fr v_r``, the delayed form's
        prediction of ``y[k + delay]``) and ``motor_target`` (NaN while motor learning is off:
        warm-up, gate, reset).

        With ``diagnostics=N > 0`` also: ``motor_gain`` (``M``, flattened, as
        :meth:`motor_gain`), ``action_raw`` (``W_ar v_r`` before the action limits),
        ``action_range`` (the range in use, low then high: :attr:`action_range`),
        ``reservoir`` (``v_r`` after the tick, whose read-outs give this tick's action and
        predictions),
        ``p_a_trace`` and ``p_p_trace`` (traces of ``P_a``, ``P_p``), ``p_a_diag_ratio``
        (largest over smallest diagonal entry of ``P_a``, a cheap conditioning indicator) and
        ``p_a_cond`` (the exact 2-norm condition number of ``P_a``, O(n_r^3), recomputed every
        ``N`` ticks and held in between).  Off by default so the hot loop stays lean.

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> run = ic.simulate(ic.plants.make("rnn-converging", seed=1),
        ...                   IDRNN(seed=0, warmup=20, diagnostics=50), 0.5, steps=60,
        ...                   record=("motor_gain", "p_a_cond"))
        >>> run.signals["motor_gain"].shape, bool(run.signals["p_a_cond"][-1] >= 1.0)
        ((60, 1), True)
        """
        return self._signals

    def motor_gain(self) -> np.ndarray:
        """``M = W W_ra``, the network's estimate of the action's effect on its prediction."""
        return self._readout() @ self.W_ra

    def frozen(self) -> IDRNN:
        """A learning-off copy with the current weights and activity (state: ``v_r, v_p, v_a``).

        Examples
        --------
        >>> ctrl = IDRNN(seed=0)
        >>> ctrl.frozen().state.flat.size
        102
        """
        params = {k: v for k, v in self.params.items() if k in PRESETS[self.preset]}
        params["preview"] = self.preview
        params["u_min"], params["u_max"] = self.action_range  # the range in use, fixed
        params["u_start"] = math.inf
        twin = IDRNN(delay=self.delay, preset=self.preset, seed=self.seed, n_y=self.n_y,
                     n_u=self.n_u, controlled=self.controlled.tolist(), learn=False, **params)
        twin._frozen_weights = StateVector(
            {k: v for k, v in self._weights.layout.items() if k.startswith("W_")})
        for name in twin._frozen_weights.layout:
            getattr(twin._frozen_weights, name)[...] = getattr(self._weights, name)
        for name in twin.state.layout:
            getattr(twin.state, name)[...] = getattr(self.state, name)
        return twin
