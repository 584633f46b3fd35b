"""The IDRNN controller: Algorithm 2, Algorithm 3 and Algorithm 2 through a dead time, from the
paper steps of :mod:`~ideomotor_ctrl.controllers.idrnn.steps`.

A tick (:meth:`IDRNN.step`) is planned by :meth:`IDRNN._plan`, which forms the action without
touching the state, then committed; :meth:`IDRNN.output` is the plan alone, so it returns the
very action :meth:`IDRNN.step` returns.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ... import rls
from ...reservoir import Reservoir
from ...state import StateVector
from ..base import (
    ControllerFault,
    StatefulController,
    declared_dead_time,
    normalised_limits,
    warn_if_short_of_dead_time,
)
from . import steps
from .actuation import Actuation, babble_sequence
from .config import PRESETS, IDRNNConfig, field_names, through_dead_time
from .diagnostics import diagnose
from .steps import MotorStatus, MotorStep


@dataclass
class _Tick:
    """A planned tick: the activity it ran from, motor learning, the action."""

    v_r: np.ndarray  # the activity lines 8-9 and 11 ran from (rolled through the dead time)
    v_act: np.ndarray  # line 11's reservoir, from which the action is read
    v_now: np.ndarray | None  # the dead-time form: the reservoir of tick k
    prediction: np.ndarray | None  # the dead-time form: W_pr v_now
    motor: MotorStep
    u: np.ndarray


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
        The parameter set the other parameters default to
        (:data:`~ideomotor_ctrl.controllers.idrnn.PRESETS`).
    seed : int, SeedSequence or Generator, optional
        Fixes the random weights and the babbling.
    n_y, n_u, controlled, learn
        Numbers of outputs and actions, the outputs that follow the reference, the frozen form.
    n_r, sigma, kappa, gamma, leak, tau, bias, alpha, eta : optional
        The reservoir (equation 1) and the perception (line 15).
    lambda_p, lambda_a, lambda_f, mu_p, mu_a, mu_f, p_a_trace_max : optional
        The three RLS read-outs (Algorithm 1).
    reservoir_scale, motor_target, regularizer, symmetrize, pr_init_std : optional
        Readings of the paper (docs/readings.rst).
    u_min, u_max, u_start, widen_after, du_max : optional
        Actuation (:mod:`~ideomotor_ctrl.controllers.idrnn.actuation`).
    innovation, warmup, babble_amplitude, babble_coefficient, preview, p_reset : optional
        Motor learning and the warm-up.
    regularize_every, diagnostics : optional
        Cost of line 1 of Algorithm 1, and the opt-in diagnostic signals.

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
                 n_r: int | None = None, sigma: float | None = None,
                 kappa: float | None = None, gamma: float | None = None,
                 leak: float | None = None, tau: float | None = None,
                 bias: float | None = None, alpha: float | None = None,
                 eta: float | None = None, lambda_p: float | None = None,
                 lambda_a: float | None = None, lambda_f: float | None = None,
                 mu_p: float | None = None, mu_a: float | None = None,
                 mu_f: float | None = None, p_a_trace_max: float | None = None,
                 reservoir_scale: str | None = None, motor_target: str | None = None,
                 regularizer: str | None = None, symmetrize: bool | None = None,
                 pr_init_std: float | None = None, u_min=None, u_max=None, u_start=None,
                 widen_after: int | None = None, du_max=None, innovation: float | None = None,
                 warmup: int | None = None, babble_amplitude: float | None = None,
                 babble_coefficient: float | None = None, preview: int | None = None,
                 p_reset: bool | None = None, regularize_every: int | None = None,
                 diagnostics: int | None = None):
        given = {k: v for k, v in locals().items() if k in field_names() and v is not None}
        if not isinstance(preset, str) or preset not in PRESETS:
            raise ValueError(f"preset={preset!r} is not allowed: choose one of {list(PRESETS)}")
        if isinstance(controlled, np.ndarray):
            given["controlled"] = tuple(controlled.tolist())
        elif isinstance(controlled, list):
            given["controlled"] = tuple(controlled)
        self._build(PRESETS[preset].replace(**given).resolved(), seed, preset)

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
        twin = cls.__new__(cls)
        twin._build(config.resolved(), seed, preset)
        return twin

    @staticmethod
    def resolve(params: dict, *, plant=None) -> dict:
        """Every parameter, resolved, of the IDRNN ``IDRNN(**params)`` (or
        ``IDRNN.for_plant(plant, **params)``) without drawing its weights; ``preset`` and
        ``seed`` are not among them.

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> p = IDRNN.resolve({}, plant=ic.plants.make("rnn-delayed"))
        >>> p["dead_time"], p["alpha"], p["preview"]
        (50, 0.0, 50)
        """
        params = dict(params)
        preset = params.pop("preset", "default")
        params.pop("seed", None)
        if plant is not None:
            params = _plant_params(plant, params, preset)
        if preset not in PRESETS:
            raise ValueError(f"preset={preset!r} is not allowed: choose one of {list(PRESETS)}")
        return PRESETS[preset].replace(**params).resolved().as_dict()

    def _build(self, cfg: IDRNNConfig, seed, preset: str) -> None:
        """Draw the weights and set up the state of the resolved configuration ``cfg``."""
        self.config, self.preset, self.seed = cfg, preset, seed
        self.params = cfg.as_dict()
        for name in field_names():
            if name not in ("u_min", "u_max", "u_start", "du_max", "controlled"):
                setattr(self, name, getattr(cfg, name))
        ctl = range(cfg.n_y) if cfg.controlled is None else cfg.controlled
        self.controlled = np.array(list(ctl))
        self.actuation = Actuation(n_u=cfg.n_u, u_min=cfg.u_min, u_max=cfg.u_max,
                                   u_start=cfg.u_start, widen_after=cfg.widen_after,
                                   du_max=cfg.du_max, learn=cfg.learn)
        act = self.actuation
        self.u_min, self.u_max, self.u_start, self.du_max = (act.u_min, act.u_max, act.u_start,
                                                             act.du_max)
        self.lookahead = cfg.delay
        self.p_resets = 0
        rng = np.random.default_rng(seed)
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
        self.state = StateVector(self._layout())
        self._work = rls.RLSWorkspace(cfg.n_r)
        self._h = np.empty(cfg.n_r)
        self._v_free = np.empty(cfg.n_r)
        self._signals: dict[str, np.ndarray] = {}
        self._cond = math.nan
        self.signal_units = {"prediction": "y", "perception": "y", "future": "y",
                             "motor_target": "u"}
        self.reset()

    @classmethod
    def for_plant(cls, plant, **params) -> IDRNN:
        """An IDRNN sized for ``plant``, with the plant's actuator limits (normalised units);
        where the plant declares a dead time and neither ``delay`` nor ``dead_time`` is given,
        the default preset runs Algorithm 2 through it (``dead_time = plant.delay``).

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
        params = _plant_params(plant, params, params.get("preset", "default"))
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
    def _layout(self) -> dict[str, tuple[int, ...]]:
        n, q, n_u = self.n_r, self.controlled.size, self.n_u
        layout = {"v_r": (n,), "v_p": (self.n_y,), "v_a": (n_u,)}
        if self.dead_time:  # the actions on their way, u[k-1-D] .. u[k-2] (v_a is u[k-1])
            layout["pipeline"] = (self.dead_time, n_u)
        weights = {"W_pr": (self.n_y, n), "W_ar": (n_u, n)}
        if self.delay:
            weights["W_fr"] = (q, n)
        if not self.learn:
            return layout
        layout |= {"tick": ()} | weights | {"P_p": (n, n), "P_a": (n, n)}
        if self.delay:
            layout |= {"P_f": (n, n), "history": (self.delay + 1, n)}
        if self.actuation.widening:  # the range in use, and ticks held at each limit
            layout |= {"u_low": (n_u,), "u_high": (n_u,), "u_held": (2, n_u)}
        return layout

    def reset(self) -> None:
        """Back to the initial state of Algorithm 2 (3): activity 0, ``W_ar`` 0, ``P = eta I``."""
        s = self.state
        s.flat[...] = 0.0
        if not self.learn:
            return
        (s.W_fr if self.delay else s.W_pr)[...] = self._readout0
        for name in ("P_p", "P_a") + (("P_f",) if self.delay else ()):
            np.fill_diagonal(getattr(s, name), self.eta)
        if self.actuation.widening:
            s.u_low[...], s.u_high[...] = self.actuation.start

    # --- the algorithm ----------------------------------------------------------------------
    @property
    def _weights(self) -> StateVector:
        return self.state if self.learn else self._frozen_weights

    @property
    def tick(self) -> int:
        """Number of ticks run since the last reset (0 for the frozen form, which has no clock)."""
        return int(self.state.get("tick")) if self.learn else 0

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
        return w.W_fr if self.delay else w.W_pr[self.controlled]

    def _mu(self, mu: float, tick: int) -> float:
        """``mu * K`` every ``K = regularize_every`` ticks, else 0 (line 1 of Algorithm 1)."""
        K = self.regularize_every
        if K == 1:
            return mu
        return mu * K if tick % K == 0 else 0.0

    def _motor(self, y, r, tick: int, v_r, drive, error) -> MotorStep:
        """Lines 8-9 formed from the activity ``v_r`` and ``drive`` (pure, O(n_r^2))."""
        W_ar = self._weights.W_ar
        if not self.learn or tick < self.warmup:
            return MotorStep(MotorStatus.OFF, W_ar)
        W = self._readout()
        M = steps.motor_gain(W, self.W_ra)
        res, beta = self.reservoir, self.innovation if not self.delay else 0.0
        if beta and error is None:
            error = steps.prediction_error(y[self.controlled], W, M, res, v_r, drive,
                                           self.state.v_a, out=self._v_free)
        target = steps.motor_target(W, M, res, v_r, drive, r,
                                    divide_by_tau=self.motor_target == "derivation",
                                    innovation=beta, error=error, out=self._v_free)
        target = self.actuation.limit(target, self._bounds())
        k = steps.motor_gain_of_rls(self.state.P_a, v_r, mu=self._mu(self.mu_a, tick),
                                    lam=self.lambda_a, regularizer=self.regularizer,
                                    work=self._work, p_reset=self.p_reset)
        if k is None:
            return MotorStep(MotorStatus.RESET, W_ar)
        return MotorStep(MotorStatus.LEARN, steps.learned_motor_weights(W_ar, target, v_r, k),
                         target, k)

    def _plan(self, y: np.ndarray, r: np.ndarray) -> _Tick:
        """The tick's motor learning and action from ``(y, r)``, the state untouched."""
        s, tick = self.state, self.tick
        v_r, v_p, error, v_now, prediction = s.v_r, s.v_p, None, None, None
        if self.dead_time:
            v_r, v_p, v_now, prediction = steps.roll_through_dead_time(
                self.reservoir, s.v_r, s.v_p, s.pipeline, self._weights.W_pr, y,
                alpha=self.alpha)
            error = y[self.controlled] - prediction[self.controlled]
        drive = self.reservoir.drive(v_r, v_p, self.W_rp, out=self._h)
        motor = self._motor(y, r, tick, v_r, drive, error)
        v_act = steps.reservoir_with_action(self.reservoir, v_r, drive, self.W_ra, s.v_a)
        if self.learn and tick < self.warmup:
            u = self._babble[tick].copy()
        else:
            u = self.actuation.limit(steps.action(motor.W_ar, v_act), self._bounds(), s.v_a)
        return _Tick(v_r, v_act, v_now, prediction, motor, u)

    def _inputs(self, y, r) -> tuple[np.ndarray, np.ndarray]:
        y = np.asarray(y, dtype=float).reshape(self.n_y)
        r = np.asarray(r, dtype=float).reshape(self.controlled.size)
        return y, r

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
        y, r = self._inputs(y, r)
        try:
            return self._plan(y, r).u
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
        y, r = self._inputs(y, r)
        s, tick = self.state, self.tick
        if not (np.isfinite(y).all() and np.isfinite(r).all()):
            raise ControllerFault(f"IDRNN got a non-finite input y={y}, r={r} at tick {tick}")
        W = self._weights
        try:
            plan = self._plan(y, r)
            motor = plan.motor
            if motor.status is MotorStatus.RESET:
                self._reset_p("P_a")
            elif motor.status is MotorStatus.LEARN:  # line 9, the step _plan formed
                rls.rls_step(s.P_a, s.W_ar, motor.target, plan.v_r,
                             mu=self._mu(self.mu_a, tick), lam=self.lambda_a,
                             regularizer=self.regularizer, symmetrize=self.symmetrize,
                             work=self._work, precomputed=motor.gain,
                             trace_max=self.p_a_trace_max)
            if self.dead_time:  # the state's reservoir is tick k's
                s.v_r[...] = plan.v_now
                prediction = plan.prediction
            else:
                s.v_r[...] = plan.v_act
                prediction = np.dot(W.W_pr, s.v_r)
            if self.learn:
                self._learn_perception(y, tick)
        except rls.NumericalFault as exc:
            raise ControllerFault(f"IDRNN at tick {tick}: {exc}") from exc
        v_p = steps.perception(np.dot(W.W_pr, s.v_r, out=s.v_p), y, alpha=self.alpha,
                               out=s.v_p)  # line 15 [17]
        if self.dead_time:  # u[k-1] joins the actions on their way
            s.pipeline[:-1] = s.pipeline[1:]
            s.pipeline[-1] = s.v_a
        s.v_a[...] = plan.u  # line 16 [19]
        if self.actuation.widening and tick >= self.warmup:
            self.actuation.widen(s.v_a, s.u_low, s.u_high, s.u_held)
        if self.learn:
            s.tick[()] = tick + 1
        self._signals = {"prediction": prediction, "perception": v_p}
        if self.delay:
            self._signals["future"] = steps.future(W.W_fr, s.v_r)  # [18]
        elif self.dead_time:  # the prediction of y[k + dead_time] the action was chosen on
            self._signals["future"] = np.dot(W.W_pr, plan.v_act)
        # NaN while motor learning is off (warm-up, reset), so a record keeps its shape
        self._signals["motor_target"] = (motor.target if motor.target is not None
                                         else np.full(self.n_u, math.nan))
        if self.diagnostics:
            diagnose(self, tick)
        return s.v_a.copy()

    def _learn_perception(self, y: np.ndarray, tick: int) -> None:
        """Line 13 [14] on the new reservoir, and [15] on the one of ``delay`` ticks ago."""
        s = self.state
        common = {"regularizer": self.regularizer, "symmetrize": self.symmetrize,
                  "work": self._work, "eta": self.eta, "p_reset": self.p_reset}
        self.p_resets += steps.learn_readout(s.P_p, s.W_pr, y, s.v_r,
                                             mu=self._mu(self.mu_p, tick), lam=self.lambda_p,
                                             **common)
        d = self.delay
        if d:
            s.history[tick % (d + 1)] = s.v_r
            if tick >= d:
                past = s.history[(tick + 1) % (d + 1)]
                self.p_resets += steps.learn_readout(
                    s.P_f, s.W_fr, y[self.controlled], past, mu=self._mu(self.mu_f, tick),
                    lam=self.lambda_f, **common)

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
        ``diagnostics > 0`` also those of
        :func:`~ideomotor_ctrl.controllers.idrnn.diagnostics.diagnose`.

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
        twin._frozen_weights = StateVector(
            {k: v for k, v in self._weights.layout.items() if k.startswith("W_")})
        for name in twin._frozen_weights.layout:
            getattr(twin._frozen_weights, name)[...] = getattr(self._weights, name)
        for name in twin.state.layout:
            getattr(twin.state, name)[...] = getattr(self.state, name)
        return twin


def _plant_params(plant, params: dict, preset: str) -> dict:
    """``params`` for ``plant``: its sizes, its actuator limits where ``params`` give none, and
    its dead time where the default preset runs through it."""
    lo, hi = normalised_limits(plant)
    out = dict(params)
    out.setdefault("u_min", tuple(np.asarray(lo, dtype=float).ravel().tolist()))
    out.setdefault("u_max", tuple(np.asarray(hi, dtype=float).ravel().tolist()))
    out["n_y"], out["n_u"] = plant.n_y, plant.n_u
    dead = declared_dead_time(plant)
    if through_dead_time(params, dead, preset):
        out["dead_time"] = dead
    return out

