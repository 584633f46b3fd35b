"""The IDRNN controller: Algorithm 2, Algorithm 3 and Algorithm 2 through a dead time, from the
paper steps of :mod:`~ideomotor_ctrl.controllers.idrnn.steps`.

A tick (:meth:`IDRNN.step`) is planned by :func:`~.tick.plan`, which forms the action without
touching the state, then committed; :meth:`IDRNN.output` is the plan alone, so it returns the
very action :meth:`IDRNN.step` returns.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ... import rls
from ...reservoir import Reservoir
from ...seeding import generator
from ...state import StateVector
from ...validation import all_finite, check_plant, check_vector
from ..base import (
    ControllerFault,
    StatefulController,
    declared_dead_time,
    warn_if_short_of_dead_time,
)
from . import integral, move_plan, steps, surprise, variants
from .actuation import Actuation, babble_sequence
from .config import IDRNNConfig, field_names
from .diagnostics import diagnose
from .identity import identifying_params
from .presets import preset_config
from .sizing import plant_params, resolve_params, state_layout
from .steps import MotorStatus
from .tick import TickBuffers, plan


class IDRNN(StatefulController):
    """Ideomotor recurrent neural network controller (paper, Algorithms 2 and 3).

    Every parameter is a field of :class:`~ideomotor_ctrl.controllers.idrnn.IDRNNConfig`
    (meaning, symbol and range there); ``None`` takes the ``preset``'s value.

    Parameters
    ----------
    delay : int
        ``delta`` of Algorithm 3; 0 (default): Algorithm 2.
    dead_time : int
        ``D > 0``: Algorithm 2 through the plant's dead time of ``D`` ticks; 0 (default): off.
    preset : {"default", "paper-literal"}
        The values the other parameters default to (:data:`~.presets.PRESETS`).
    seed : int, SeedSequence or Generator, optional
        Fixes the random weights and the babbling.
    n_y, n_u, controlled, learn, n_r, sigma, kappa, gamma, leak, tau, bias, alpha, eta, \
lambda_p, lambda_a, lambda_f, mu_p, mu_a, mu_f, p_a_trace_max, reservoir_scale, motor_target, \
regularizer, symmetrize, pr_init_std, u_min, u_max, u_start, widen_after, du_max, innovation, \
warmup, babble_amplitude, babble_coefficient, preview, p_reset, regularize_every, diagnostics, \
learning, lms_rate_p, lms_rate_a, motor_from_perception, motor_goal, reward_index, reward_step, \
motor_damping, motor_from_goal, future_from_perception, future_moves, scaled_weight, \
offset_walk, trajectory_pole, future_innovation, integral_gain, integral_zone, surprise_ratio, \
surprise_ticks, surprise_hold
        As :class:`~.config.IDRNNConfig` (``learning`` to ``motor_from_perception``,
        ``motor_from_goal``, ``future_from_perception`` and ``future_moves``: :mod:`.variants`;
        ``scaled_weight``, ``offset_walk``: :mod:`.move_plan`; ``motor_goal`` to ``reward_step``:
        :mod:`.reward`; ``integral_gain`` and ``integral_zone``: :mod:`.integral`;
        ``surprise_ratio`` to ``surprise_hold``: :mod:`.surprise`).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> ctrl = ic.IDRNN(seed=0)
    >>> run = ic.simulate(ic.plants.make("rnn-converging", seed=1), ctrl,
    ...                   ic.targets.sine(period=100), steps=300)
    >>> run.status, ctrl.config.tau
    ('finished', 0.15)
    """

    def __init__(self, *, delay: int = 0, dead_time: int = 0, preset: str = "default",
                 seed=None, n_y: int = 1, n_u: int = 1, controlled=None, learn: bool = True,
                 n_r: int | None = None, sigma: float | None = None, kappa: float | None = None,
                 gamma: float | None = None, leak: float | None = None, tau: float | None = None,
                 bias: float | None = None, alpha: float | None = None, eta: float | None = None,
                 lambda_p: float | None = None, lambda_a: float | None = None,
                 lambda_f: float | None = None, mu_p: float | None = None,
                 mu_a: float | None = None, mu_f: float | None = None,
                 p_a_trace_max: float | None = None,
                 reservoir_scale: str | None = None, motor_target: str | None = None,
                 regularizer: str | None = None, symmetrize: bool | None = None,
                 pr_init_std: float | None = None, u_min=None, u_max=None, u_start=None,
                 widen_after: int | None = None, du_max=None, innovation: float | None = None,
                 warmup: int | None = None, babble_amplitude: float | None = None,
                 babble_coefficient: float | None = None, preview: int | None = None,
                 p_reset: bool | None = None, regularize_every: int | None = None,
                 diagnostics: int | None = None, learning: str | None = None,
                 lms_rate_p: float | None = None, lms_rate_a: float | None = None,
                 motor_from_perception: bool | None = None, motor_goal: str | None = None,
                 reward_index: int | None = None, reward_step: float | None = None,
                 motor_damping: float | None = None, motor_from_goal: bool | None = None,
                 future_from_perception: bool | None = None,
                 future_moves: bool | None = None, scaled_weight: float | None = None,
                 offset_walk: float | None = None,
                 trajectory_pole: float | None = None,
                 future_innovation: float | None = None,
                 integral_gain: float | None = None, integral_zone: float | None = None,
                 surprise_ratio: float | None = None, surprise_ticks: int | None = None,
                 surprise_hold: int | None = None):
        given = {k: v for k, v in locals().items() if k in field_names() and v is not None}
        if isinstance(controlled, np.ndarray):
            given["controlled"] = tuple(controlled.tolist())
        elif isinstance(controlled, list):
            given["controlled"] = tuple(controlled)
        self._build(preset_config(preset).replace(**given).resolved(), seed, preset)

    @classmethod
    def from_config(cls, config: IDRNNConfig, *, seed=None, preset: str = "default") -> IDRNN:
        """The IDRNN of ``config`` (its ``None`` resolved) with the weights of ``seed``.

        Examples
        --------
        >>> ctrl = IDRNN(seed=0, n_r=20)
        >>> IDRNN.from_config(ctrl.config, seed=0).config == ctrl.config
        True
        """
        if not isinstance(config, IDRNNConfig):
            raise TypeError(f"config={config!r} must be an IDRNNConfig")
        preset_config(preset)  # a known name: the label frozen() carries on
        twin = cls.__new__(cls)
        twin._build(config.resolved(), seed, preset)
        return twin

    @staticmethod
    def resolve(params: dict, *, plant=None) -> dict:
        """Every parameter, resolved, of ``IDRNN(**params)`` (or ``IDRNN.for_plant(plant,
        **params)``) without drawing weights (:func:`~.sizing.resolve_params`).

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> p = IDRNN.resolve({}, plant=ic.plants.make("rnn-delayed"))
        >>> p["dead_time"], p["alpha"], p["preview"]
        (50, 0.0, 50)
        """
        return resolve_params(params, plant=plant)

    def _build(self, cfg: IDRNNConfig, seed, preset: str) -> None:
        """Draw the weights and set up the state of the resolved configuration ``cfg``."""
        self.config, self.preset, self.seed = cfg, preset, seed
        self.params = identifying_params(cfg)
        for name in field_names():
            if name not in ("u_min", "u_max", "u_start", "du_max", "controlled"):
                setattr(self, name, getattr(cfg, name))
        ctl = range(cfg.n_y) if cfg.controlled is None else cfg.controlled
        self.controlled = np.array(list(ctl))
        self.actuation = act = Actuation(n_u=cfg.n_u, u_min=cfg.u_min, u_max=cfg.u_max,
                                         u_start=cfg.u_start, widen_after=cfg.widen_after,
                                         du_max=cfg.du_max, learn=cfg.learn)
        self.u_min, self.u_max, self.u_start, self.du_max = act.u_min, act.u_max, act.u_start, \
            act.du_max
        self.lookahead, self.p_resets = cfg.delay, 0
        rng = generator(seed)
        self.reservoir = Reservoir.random(
            cfg.n_r, [cfg.n_y, cfg.n_u], input_std=[cfg.kappa, cfg.gamma], sigma=cfg.sigma,
            scale=cfg.reservoir_scale, seed=rng, leak=cfg.leak, tau=cfg.tau, bias=cfg.bias)
        self.W_rr = self.reservoir.W_rr
        self.W_rp = self.reservoir.W_in[:, : cfg.n_y]
        self.W_ra = np.ascontiguousarray(self.reservoir.W_in[:, cfg.n_y :])
        rows = self.controlled.size if cfg.delay else cfg.n_y
        self._readout0 = rng.normal(0.0, cfg.pr_init_std, (rows, cfg.n_r))
        self._babble = babble_sequence(rng, ticks=cfg.warmup, n_u=cfg.n_u,
                                       amplitude=cfg.babble_amplitude,
                                       coefficient=cfg.babble_coefficient, bounds=act.start)
        self.state = StateVector(state_layout(cfg, widening=act.widening))
        # the learned weights a tick reads: the state's, the frozen form's own (frozen())
        self._weights: StateVector | None = self.state if cfg.learn else None
        # mu K of line 1 (mu_a, mu_p, mu_f), every K = regularize_every ticks (tick.plan)
        K = cfg.regularize_every
        self._line1_mus = (cfg.mu_a * K, cfg.mu_p * K, cfg.mu_f * K)
        self._work = rls.RLSWorkspace(cfg.n_r)
        q = self.controlled.size
        self._controls_all = bool(np.array_equal(self.controlled, np.arange(cfg.n_y)))
        self._integral = bool(cfg.integral_gain and cfg.learn)  # module .integral
        self._surprise = bool(cfg.surprise_ratio and cfg.learn)  # module .surprise
        self._moves = bool(cfg.future_moves and cfg.learn)  # modules .variants, .move_plan
        self._buffers = TickBuffers(cfg.n_r, cfg.n_y, cfg.n_u, q, cfg.dead_time)
        self._variant = variants.VariantBuffers(cfg) if variants.needed(cfg) else None
        stacked = {"history_p", "history_u"} & set(self.state.layout)  # [15]'s observation
        self._future = variants.FutureBuffers(cfg) if stacked else None
        self._signals, self._cond = {}, math.nan
        # the motor target signal while motor learning is off (read-only: one for every tick)
        self._no_motor_target = np.full(cfg.n_u, math.nan)
        self._no_motor_target.flags.writeable = False
        self.signal_units = {"prediction": "y", "perception": "y", "future": "y",
                             "motor_target": "u"}
        self.reset()

    @classmethod
    def for_plant(cls, plant, **params) -> IDRNN:
        """An IDRNN sized for ``plant``, with the plant's actuator limits (normalised units);
        where neither ``delay`` nor ``dead_time`` is given, the default preset runs Algorithm 2
        through a dead time the plant declares (``dead_time = plant.delay``) unless the plant's
        lag is longer, and Algorithm 3 where the plant's step response shows a dead time, an
        inverse response, a slow onset or a lag longer than its declared dead time
        (:func:`~.sizing.plant_params`).

        Warns
        -----
        UserWarning
            When ``plant`` delays its input past the output the IDRNN predicts (``delay``
            below the dead time), or ``dead_time`` is not the plant's.

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> ctrl = IDRNN.for_plant(ic.plants.make("heating-tank"), delay=20, seed=0)
        >>> [a.tolist() for a in ctrl.action_range]
        [[-1.0], [1.0]]
        """
        check_plant("plant", plant)
        params = plant_params(plant, params, params.get("preset", "default"))
        ctrl = cls(**params)
        dead = declared_dead_time(plant)
        if not ctrl.dead_time:
            warn_if_short_of_dead_time("IDRNN.for_plant", plant, ctrl.lookahead, 1)
        elif dead and ctrl.dead_time != dead:
            warnings.warn(f"IDRNN.for_plant: dead_time={ctrl.dead_time} on {plant.name}, whose "
                          f"input is delayed {dead} ticks: Algorithm 2 through the dead time "
                          f"needs the plant's to the tick; pass dead_time={dead}",
                          UserWarning, stacklevel=2)
        return ctrl

    # --- set-up -----------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the initial state of Algorithm 2 (3): activity 0, ``W_ar`` 0, ``P = eta I``."""
        s = self.state
        s.flat[...] = 0.0
        if not self.learn:
            return
        (s.W_fr if self.delay else s.W_pr)[...] = self._readout0
        for name in ("P_p", "P_a") + (("P_f",) if self.delay else ()):
            if name in s.layout:  # no P under LMS
                np.fill_diagonal(getattr(s, name), self.eta)
        if self.future_moves:
            np.fill_diagonal(s.P_g, move_plan.PRIOR)
            move_plan.close_offset(s.P_f)  # the output offset's variance (.move_plan)
        if self.actuation.widening:
            s.u_low[...], s.u_high[...] = self.actuation.start

    # --- the algorithm ----------------------------------------------------------------------
    @property
    def tick(self) -> int:
        """Number of ticks run since the last reset (0 for the frozen form, which has no clock)."""
        return int(self.state.tick[()]) if self.learn else 0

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
        s = self.state
        return (s.u_low, s.u_high) if self.actuation.widening else self.actuation.start

    def _readout(self) -> np.ndarray:
        """The read-out whose output motor learning drives to ``r``: ``W_pr|`` or ``W_fr``."""
        w = self._weights
        if self.delay:
            return w.W_fr
        return w.W_pr if self._controls_all else w.W_pr[self.controlled]

    def output(self, y, r) -> np.ndarray:
        """The action :meth:`step` returns for ``(y, r)``, bit for bit, without changing the
        state (O(n_r^2); python-control's output function calls it).

        Examples
        --------
        >>> import numpy as np
        >>> ctrl = IDRNN(seed=0, warmup=0)
        >>> u = ctrl.output([0.1], [0.2])
        >>> bool(np.array_equal(u, ctrl.step([0.1], [0.2])))
        True
        """
        y = check_vector(y, self.n_y, "y", "IDRNN", "n_y, one per plant output")
        r = check_vector(r, self.controlled.size, "r", "IDRNN", "one per output in controlled")
        if self._integral:
            r = integral.shifted(r, self.state.integral, out=self._buffers.shown)
        try:
            return plan(self, y, r).u.copy()
        except rls.NumericalFault as exc:
            raise ControllerFault(f"IDRNN at tick {self.tick}: {exc}") from exc

    def step(self, y, r) -> np.ndarray:
        """One pass of Algorithm 2 (3) with stimuli ``y[k]`` and target ``r``; returns ``u[k]``.

        Raises
        ------
        ControllerFault
            When ``y`` or ``r`` is not finite or an RLS step would write non-finite values; the
            learned weights are left as they were before that RLS step.

        Examples
        --------
        >>> ctrl = IDRNN(seed=0)
        >>> ctrl.step([0.0], [0.5]).shape, ctrl.tick
        ((1,), 1)
        """
        y = check_vector(y, self.n_y, "y", "IDRNN", "n_y, one per plant output")
        r = check_vector(r, self.controlled.size, "r", "IDRNN", "one per output in controlled")
        s, tick = self.state, self.tick
        if not all_finite(y, r):
            raise ControllerFault(f"IDRNN got a non-finite input y={y}, r={r} at tick {tick}")
        W = self._weights
        shown = (integral.shifted(r, s.integral, out=self._buffers.shown) if self._integral
                 else r)
        try:
            planned = plan(self, y, shown, tick)
            motor, mus = planned.motor, planned.mus
            if motor.status is MotorStatus.RESET:
                self._reset_p("P_a")
            elif motor.observation is not None:  # line 9 of LMS, or fully connected
                variants.commit_motor(self, motor, mus[0])
            elif motor.status is MotorStatus.LEARN:  # line 9: the step plan() formed
                rls.rls_step(s.P_a, s.W_ar, motor.target, planned.v_r,
                             mu=mus[0], lam=self.lambda_a,
                             regularizer=self.regularizer, symmetrize=self.symmetrize,
                             work=self._work, precomputed=motor.gain,
                             trace_max=self.p_a_trace_max, error=motor.error,
                             new_weights=motor.W_ar)
            prediction, perceived = self._buffers.prediction, planned.perception
            if self.dead_time:  # the state's reservoir is tick k's
                s.v_r[...] = planned.v_now
                prediction[...] = planned.prediction
            elif perceived is not None and perceived.prediction is not None:
                s.v_r[...] = planned.v_act  # W_pr v_r as the fully connected plan formed it
                prediction[...] = perceived.prediction
            else:
                s.v_r[...] = planned.v_act
                W.W_pr.dot(s.v_r, prediction)
            if self.learn:
                if self._moves and self.future_innovation:  # module .move_plan
                    move_plan.commit_disturbance(
                        self, y if self._controls_all else y[self.controlled], r, tick,
                        planned.disturbance, variants.future_perception(self))
                self._learn_perception(y, tick, prediction, mus, planned.perception)
        except rls.NumericalFault as exc:
            raise ControllerFault(f"IDRNN at tick {tick}: {exc}") from exc
        future = None
        if self.delay:  # [18], on v_r and the perception that drove it ([17] writes the next)
            future = steps.future(W.W_fr, s.v_r, variants.future_perception(self), s.v_p)
            if self._moves:  # and the moves the reference drives, as line 8 planned them
                move_plan.add_planned_effect(self, tick, future)
        if planned.perception is not None:  # line 15 as the fully connected plan formed it,
            v_p = s.v_p                       # on the weights line 13 has just written
            v_p[...] = planned.perception.v_p
        else:
            v_p = steps.perception(W.W_pr.dot(s.v_r, s.v_p), y, alpha=self.alpha,
                                   out=s.v_p)  # line 15 [17]
        if self.dead_time:  # u[k-1] joins the actions on their way
            s.pipeline[:-1] = s.pipeline[1:]
            s.pipeline[-1] = s.v_a
        s.v_a[...] = planned.u  # line 16 [19]
        if self._moves:  # u[k] and r[k]: [15]'s actions' changes and their plan
            s.history_u[tick % (self.delay + 1)] = planned.u
            if self.scaled_weight:
                move_plan.commit_action_mean(self, planned.u, tick)
            s.history_g[tick % s.history_g.shape[0]] = r
        if self.motor_from_goal and self.learn:  # the goal u[k] was read with, for line 9
            s.v_g[...] = shown
        if self._integral:  # r[k] - y[k], r[k] shown preview ticks ago (module .integral)
            due = (integral.due(s.integral_queue, r, tick, self._buffers.due)
                   if self.preview else r)
            if tick >= self.warmup and tick >= self.preview:
                integral.integrate(s.integral, due,
                                   y if self._controls_all else y[self.controlled],
                                   gain=self.integral_gain, zone=self.integral_zone,
                                   work=self._buffers.integral_error)
        if self._surprise:  # module .surprise; r: the reference as given, not shifted
            if tick >= self.warmup:
                surprise.commit(s.surprise, planned.error2, fired=planned.surprised,
                                ticks=self.surprise_ticks, first=tick == self.warmup)
            surprise.held(s.surprise, s.surprise_reference, r)
        if self.actuation.widening and tick >= self.warmup:
            self.actuation.widen(s.v_a, s.u_low, s.u_high, s.u_held)
        if self.learn:
            s.tick[()] = tick + 1
        self._signals = {"prediction": prediction, "perception": v_p}
        if self.delay:
            self._signals["future"] = future
        elif self.dead_time:  # the prediction of y[k + dead_time] the action was chosen on
            self._signals["future"] = W.W_pr.dot(planned.v_act)
        # NaN while motor learning is off (warm-up, reset), so a record keeps its shape
        self._signals["motor_target"] = (motor.target if motor.target is not None
                                         else self._no_motor_target)
        if self.diagnostics:
            diagnose(self, tick)
        return s.v_a.copy()

    def _learn_perception(self, y: np.ndarray, tick: int, prediction: np.ndarray,
                          mus: tuple[float, float, float],
                          planned: variants.PlannedPerception | None = None) -> None:
        """Line 13 [14] on the new reservoir (``prediction = W_pr v_r``; ``planned``: the
        step the fully connected plan formed), and [15] on the one of ``delay`` ticks ago
        (with ``future_from_perception`` on it and the perception that drove it; ``mus``:
        those of ``tick``, :attr:`~.tick.TickPlan.mus`)."""
        s = self.state
        if planned is not None and planned.error is not None:  # y - W_pr v_r, as planned
            error = planned.error
        else:
            error = np.subtract(y, prediction, out=self._buffers.perception_error)
        self.p_resets += variants.learn_readout(self, "P_p", s.W_pr, y, s.v_r, mu=mus[1],
                                                lam=self.lambda_p, error=error, planned=planned)
        d = self.delay
        if d:
            s.history[tick % (d + 1)] = s.v_r
            if self.future_from_perception:  # the perception that drove v_r (line [11])
                s.history_p[tick % (d + 1)] = s.v_p
            if tick >= d:
                past = steps.oldest_slot(tick, d)
                x = y if self._controls_all else y[self.controlled]
                if self._future is not None:
                    changes = (move_plan.moves_after(self, tick) if self.future_moves
                               else None)  # [15]'s moves (module .move_plan)
                    self.p_resets += variants.learn_future(
                        self, x, s.history[past],
                        s.history_p[past] if self.future_from_perception else None, mus[2],
                        changes, move_plan.forgetting(self, tick) if self.future_moves else None)
                    if changes is not None:
                        move_plan.learn_plan(self, changes, tick)
                else:
                    self.p_resets += variants.learn_readout(self, "P_f", s.W_fr, x,
                                                            s.history[past], mu=mus[2],
                                                            lam=self.lambda_f)

    def _reset_p(self, name: str) -> None:
        """``P <- eta I`` (the ``p_reset`` remedy); counted in ``p_resets``."""
        P = getattr(self.state, name)
        P[...] = 0.0
        np.fill_diagonal(P, self.eta)
        self.p_resets += 1

    # --- inspection, checkpoints, frozen form -----------------------------------------------
    def signals(self) -> dict[str, np.ndarray]:
        """Internal signals of the last tick: ``prediction`` (``W_pr v_r`` before learning on
        ``y[k]``), ``perception`` (``v_p``), ``future`` (the prediction of ``y[k + delay]``, or
        of ``y[k + dead_time]``) and ``motor_target`` (NaN while motor learning is off); with
        ``diagnostics > 0`` also those of :func:`~.diagnostics.diagnose`.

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
        """``M = W W_ra``, the network's estimate of the action's effect on its prediction.

        Examples
        --------
        >>> IDRNN(seed=0).motor_gain().shape
        (1, 1)
        """
        return steps.motor_gain(self._readout(), self.W_ra)

    def frozen(self) -> IDRNN:
        """A learning-off copy with the current weights and activity (state: ``v_r, v_p, v_a``),
        the action range in use fixed.

        Examples
        --------
        >>> ctrl = IDRNN(seed=0)
        >>> ctrl.frozen().state.flat.size
        102
        """
        lo, hi = self.action_range
        cfg = self.config.replace(learn=False, u_min=tuple(lo.tolist()),
                                  u_max=tuple(hi.tolist()), u_start=math.inf)
        twin = IDRNN.from_config(cfg, seed=self.seed, preset=self.preset)
        frozen = StateVector({k: v for k, v in self._weights.layout.items() if k[:2] == "W_"})
        for target, source in ((frozen, self._weights), (twin.state, self.state)):
            for name in target.layout:
                getattr(target, name)[...] = getattr(source, name)
        twin._weights = frozen
        return twin
