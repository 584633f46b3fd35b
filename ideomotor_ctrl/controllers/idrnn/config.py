"""The IDRNN's parameters as one typed, validated value (its two presets: :mod:`.presets`).

Examples
--------
>>> cfg = IDRNNConfig().resolved()
>>> cfg.algorithm, cfg.tau, cfg.preview
('instantaneous', 0.15, 0)
>>> IDRNNConfig(delay=20).resolved().tau
0.1
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ...reservoir import SCALES
from ...rls import REGULARIZERS
from ...validation import check_choice, check_indices, check_int, check_real
from .defaults import resolve
from .reward import MOTOR_GOALS

MOTOR_TARGETS = ("derivation", "printed")
#: How the read-outs learn: Algorithm 1 (RLS), the paper's LMS equation with a fixed step, or
#: that equation with the step normalised by the observation's energy (NLMS).
LEARNING_RULES = ("rls", "lms", "nlms")
ALGORITHMS = ("instantaneous", "delayed", "dead-time")

Limit = float | tuple[float, ...]

# (name, low, high, low_open, high_open, allow_inf) of the real fields; None: may be None
_REALS = {
    "sigma": (0.0, math.inf, False, False, False), "kappa": (0.0, math.inf, False, False, False),
    "gamma": (0.0, math.inf, False, False, False), "leak": (0.0, math.inf, False, False, False),
    "tau": (0.0, math.inf, True, False, False), "bias": (-math.inf, math.inf, False, False, False),
    "alpha": (0.0, 1.0, False, False, False), "eta": (0.0, math.inf, True, False, False),
    "lambda_p": (0.0, 1.0, True, False, False), "lambda_a": (0.0, 1.0, True, False, False),
    "lambda_f": (0.0, 1.0, True, False, False), "mu_p": (0.0, math.inf, False, False, False),
    "mu_a": (0.0, math.inf, False, False, False), "mu_f": (0.0, math.inf, False, False, False),
    "p_a_trace_max": (0.0, math.inf, True, False, True),
    "pr_init_std": (0.0, math.inf, False, False, False),
    "innovation": (0.0, 1.0, False, False, False),
    "babble_amplitude": (0.0, math.inf, False, False, False),
    "babble_coefficient": (0.0, 1.0, False, True, False),
    "reward_step": (0.0, math.inf, True, False, False),
    "lms_rate_p": (0.0, math.inf, True, False, False),
    "lms_rate_a": (0.0, math.inf, True, False, False),
    "motor_damping": (0.0, math.inf, False, False, False),
    "trajectory_pole": (0.0, 1.0, False, True, False),
    "future_innovation": (0.0, 1.0, False, False, False),
    "integral_gain": (0.0, math.inf, False, False, False),
    "integral_zone": (0.0, math.inf, True, False, False),
    "surprise_ratio": (0.0, math.inf, False, False, False),
    "scaled_weight": (0.0, math.inf, False, False, False),
    "offset_walk": (0.0, math.inf, False, False, False),
}
_INTS = {"delay": 0, "dead_time": 0, "n_y": 1, "n_u": 1, "n_r": 1, "widen_after": 0,
         "warmup": 0, "regularize_every": 1, "diagnostics": 0, "preview": 0,
         "surprise_ticks": 1, "surprise_hold": 0}
_BOOLS = ("learn", "symmetrize", "p_reset", "motor_from_perception", "motor_from_goal",
          "future_from_perception", "future_moves")
_CHOICES = {"reservoir_scale": SCALES, "motor_target": MOTOR_TARGETS,
            "regularizer": REGULARIZERS, "learning": LEARNING_RULES, "motor_goal": MOTOR_GOALS}
#: Fields a preset may leave ``None``, filled by :meth:`IDRNNConfig.resolved`.
RESOLVED_LATE = ("sigma", "kappa", "gamma", "tau", "alpha", "lambda_p", "lambda_f", "mu_f",
                 "innovation",
                 "preview", "motor_from_perception", "motor_from_goal", "mu_a", "mu_p",
                 "future_from_perception", "future_moves", "future_innovation",
                 "integral_gain", "surprise_ratio", "scaled_weight", "offset_walk")


def _is_real(value) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_)


def _limit(name: str, value, n_u: int, *, positive: bool) -> Limit:
    """A limit field checked: a real or ``n_u`` reals (``+-inf`` allowed), kept as given."""
    values = value if isinstance(value, tuple | list | np.ndarray) else (value,)
    values = np.asarray(values, dtype=object).ravel().tolist()
    if not all(_is_real(v) for v in values):
        raise TypeError(f"{name}={value!r} must be a real number or {n_u} of them")
    if len(values) not in (1, n_u):
        raise ValueError(f"{name}={value!r} has {len(values)} entries: allowed 1 or n_u={n_u}")
    out = tuple(float(v) for v in values)
    if any(math.isnan(v) for v in out) or (positive and any(v <= 0.0 for v in out)):
        raise ValueError(f"{name}={value!r} is out of range: allowed > 0 (inf: none)")
    return out[0] if np.ndim(value) == 0 else out


@dataclass(frozen=True)
class IDRNNConfig:
    """Every parameter of an :class:`~ideomotor_ctrl.controllers.idrnn.IDRNN`.

    The field defaults are the ``"default"`` preset; a ``None`` is filled for the algorithm by
    :meth:`resolved` (:mod:`.defaults`).  Why each default: ``docs/idrnn-defaults.md``.

    Parameters
    ----------
    delay : int
        ``delta`` of Algorithm 3, ``>= 0``; 0 runs Algorithm 2.  Default 0.
    dead_time : int
        ``D >= 0``: Algorithm 2 run through a plant's dead time of ``D`` ticks (the plant's
        ``InputDelay``; not in the paper; needs ``delay = 0``).  Default 0 (off).
    n_y, n_u : int
        Numbers of measured outputs (``n_p``) and actions (``n_a``), ``>= 1``.  Default 1.
    controlled : tuple of int, optional
        Indices of the outputs that follow the reference (``q`` of them); ``None``: all.
    learn : bool
        False: the frozen form (weights fixed, state = activity).  Default True.
    n_r : int
        Reservoir size ``n_r >= 1``.  Default 100.
    sigma, kappa, gamma : float, optional
        Stds of ``W_rr``, ``W_rp``, ``W_ra`` (equation 1), ``>= 0``; ``None``: by algorithm.
    leak, tau, bias : float
        ``l >= 0``, ``tau > 0`` and the offset of ``s(x) = tanh(x + bias)`` (equation 1).
        Defaults 1, ``None`` (by algorithm and horizon), 0.01.
    alpha : float, optional
        Weight of the stimuli in the perception (line 15), in ``[0, 1]``; ``None``: by algorithm.
    eta : float
        ``P_p, P_a, P_f <- eta I`` at start, ``> 0``.  Default 1.
    lambda_p, lambda_a, lambda_f : float, optional
        Forgetting factors in ``(0, 1]`` (Algorithm 1); ``lambda_p=None``: by algorithm,
        ``lambda_f=None``: ``lambda_p`` (with ``future_moves`` 0.997).  With
        ``future_moves`` [15] forgets at ``lambda_p`` until
        :data:`~.move_plan.SHORT_MEMORY_TICKS` after the warm-up, at ``lambda_f`` afterwards.
        ``lambda_a`` default 0.9.
    mu_p, mu_a, mu_f : float, optional
        Non-fading regularisation ``>= 0`` (Algorithm 1, line 1).  Defaults ``None``:
        ``mu_p`` 1e-7 and ``mu_a`` 1e-4 (both 1e-10 for the reward form, which was not
        measured with them); ``mu_f`` 1e-4 where the future read-out reads the perception
        with a ``delay`` of at most :data:`~.defaults.SHORT_HORIZON`, else 1e-3.
    p_a_trace_max : float
        ``> 0``: after line 9 a ``P_a`` of larger trace is scaled down to it; ``inf``: off.
        Default 1e10.
    reservoir_scale : {"sqrt_n", "literal"}
        ``W_rr``'s std ``sigma / sqrt(n_r)`` or ``sigma``: the paper's reading 1
        (docs/readings.rst).  Default "sqrt_n".
    motor_target : {"derivation", "printed"}
        Line 8 divided by ``tau`` (the derivation after equation 4) or as printed: the paper's
        reading 2 (docs/readings.rst).  Default "derivation".
    regularizer : {"safe", "first-order", "exact"}
        Form of Algorithm 1's line 1 (:mod:`ideomotor_ctrl.rls`).  Default "safe".
    symmetrize : bool
        Keep ``P`` symmetric: the paper's reading 3 (docs/readings.rst).  Default True.
    pr_init_std : float
        Std ``>= 0`` of the initial ``W_pr`` (Algorithm 2) or ``W_fr`` (Algorithm 3).  Default 1.
    u_min, u_max : float or tuple of float
        The actuator's limits in normalised units (one, or one per action); default none.
    u_start : float or tuple of float
        ``> 0``: the action range starts at ``c +- u_start`` within ``[u_min, u_max]``, ``c``
        its centre; ``inf``: ``[u_min, u_max]`` from the start.  Default 10.
    widen_after : int
        ``N >= 0``: a limit the action held ``N`` ticks doubles its distance from ``c``; 0:
        the range stays.  Default 50.
    du_max : float or tuple of float
        Rate limit ``|u[k] - u[k-1]| <= du_max``, ``> 0``; ``inf`` (default): none.
    innovation : float, optional
        ``beta`` in ``[0, 1]``, Algorithm 2 only (refused above 0 with ``delay``; Algorithm
        3's is ``future_innovation``): line 8 aims at ``r - beta (y[k] - yhat[k])``.
        Default ``None``: 1 where RLS tracks without a dead time, else 0.5.
    warmup : int
        Ticks ``>= 0`` of motor learning off with AR(1) babbling actions.  Default 500.
    babble_amplitude, babble_coefficient : float
        Stationary std ``>= 0`` and coefficient in ``[0, 1)`` of the babbling.  Defaults 1, 0.9.
    preview : int, optional
        Ticks ``>= 0`` of reference preview asked of ``simulate``; ``None``: ``delay +
        dead_time``.
    p_reset : bool
        An RLS step that would make ``P`` indefinite resets it to ``eta I`` (counted in
        ``p_resets``) instead of raising.  Default True.
    regularize_every : int
        ``K >= 1``: Algorithm 1's line 1 every ``K``-th tick with ``K mu``.  Default 10.
    diagnostics : int
        ``N >= 1``: :meth:`~ideomotor_ctrl.controllers.idrnn.IDRNN.signals` gives the
        diagnostic signals too (``P_a``'s condition number every ``N`` ticks); 0 (default): off.
    learning : {"rls", "lms", "nlms"}
        How ``W_pr``, ``W_fr`` and ``W_ar`` learn: Algorithm 1 (default), the paper's equation
        LMS algo with a fixed step, or with the step normalised, ``rate / (eps + |v|^2)``.
        Under LMS no ``P`` matrix is kept, and ``eta``, ``lambda_*``, ``mu_*``,
        ``p_a_trace_max``, ``regularizer``, ``symmetrize``, ``p_reset`` are unused.
    lms_rate_p, lms_rate_a : float
        Steps of the perceptive (``W_pr``, ``W_fr``) and motor (``W_ar``) LMS rules
        (``eps_p``, ``eps_a``), ``> 0``; below 2 for ``"nlms"``.  Defaults 0.1, 0.01 (chosen
        for ``"nlms"`` on tuning seeds: ``studies/extensions/lms_rates.md``).
    motor_from_perception : bool, optional
        The fully connected variant of the paper's conclusion: the action also reads the
        perception, ``v_a = W_ar v_r + W_ap v_p`` (:mod:`.variants`); needs ``dead_time = 0``.
        ``None`` (default): True for RLS tracking by Algorithms 2 and 3 (where it measured
        better, ``docs/idrnn-defaults.md``), False through a dead time, under LMS and for the
        reward form (the paper-literal preset: False).
    motor_from_goal : bool, optional
        The fully connected variant's motor area also reads the goal it is shown,
        ``v_a = W_ar v_r + W_ap v_p + W_ag r`` (:mod:`.variants`); needs
        ``motor_from_perception``.  ``None`` (default): True for Algorithm 2 where the action
        reads the perception, False for Algorithm 3 and otherwise (where it measured better,
        ``docs/idrnn-defaults.md``; the paper-literal preset: False).
    motor_goal : {"track", "reward"}
        What motor learning pursues: the target ``r`` (lines 8-9) or, ``"reward"``, a higher
        predicted reward, the stimulus ``reward_index`` (:mod:`.reward`; ``r`` is not read).
        Default "track".
    reward_index : int, optional
        The stimulus that is the reward, in ``[0, n_y - 1]``, with ``motor_goal="reward"``
        only; ``None``: the last (``n_y - 1``).  ``controlled`` is ``(reward_index,)``.
    reward_step : float
        ``eps > 0`` of the reward form's line 8, ``y_m = W_ar v_r + eps M_R'``.  Default 1.
    motor_damping : float
        ``d >= 0``: line 8's ``M^+`` is the damped least-squares inverse with ``delta = d
        s_max(M)``, bounded where ``M`` is (nearly) singular
        (:func:`~ideomotor_ctrl.controllers.idrnn.steps.pseudo_inverse`; not in the paper);
        0 (default): the pseudo-inverse.
    future_from_perception : bool, optional
        Algorithm 3's future read-out also reads the perception, ``v_f = W_fr v_r + W_fp
        v_p`` with ``v_p`` the perception that drove ``v_r`` (:mod:`.variants`; not in the
        paper); changes nothing without ``delay``.  Default ``None``: on in Algorithm 3 where
        RLS tracks with a ``delay`` of at most :data:`~.defaults.SHORT_HORIZON`
        (``studies/control_tasks/short_horizon.md``), else off.
    future_moves : bool, optional
        Algorithm 3's future read-out is learned as an open-loop predictor (not in the paper):
        its observation also holds the changes of the actions after the activity,
        ``u[t + j] - u[t - 1]`` for ``j < delay``, with weights ``W_fu``
        and a constant, the output's offset (:func:`~.variants.learn_future`); line 8 predicts
        with the moves the reference drives, learned from its changes, and the others left
        out; ``future_innovation`` is then the output disturbance's, fed back in holds
        (:mod:`.move_plan`).  Needs ``delay`` and RLS.
        Default ``None``: on where RLS tracks with a ``delay`` beyond
        :data:`~.defaults.SHORT_HORIZON` (``studies/control_tasks/future_moves.md``), else off.
    scaled_weight, offset_walk : float, optional
        With ``future_moves`` (:mod:`.move_plan`; not in the paper), ``>= 0``: the weight ``s``
        of the moves [15] also reads scaled by where the action stood, ``c du`` with ``c = s
        (u[t - 1] - ubar) / h``, and the growth of the output offset's variance each tick the
        disturbance stands out in a hold; 0: off.  Defaults ``None``: with ``future_moves``
        :data:`~.defaults.SCALED_WEIGHT` and :data:`~.defaults.OFFSET_WALK`, else 0.
    trajectory_pole : float
        ``a`` in ``[0, 1)``: line 8 aims along a reference trajectory from the output, at
        ``r - a^h (r - y[k])`` for the output ``h`` ticks ahead (1, or ``delay``), instead of
        at ``r`` (:func:`~ideomotor_ctrl.controllers.idrnn.steps.reference_trajectory`; not in
        the paper).  Default 0: ``r`` (``studies/control_tasks/reference_trajectory.md``).
    future_innovation : float, optional
        ``beta`` in ``[0, 1]`` of Algorithm 3: line 8 aims at ``r - beta (y[k] - yhat[k])``
        with ``yhat[k]`` the future read-out's prediction of ``y[k]`` from ``delay`` ticks
        before (:func:`~ideomotor_ctrl.controllers.idrnn.steps.horizon_error`; not in the
        paper); with ``future_moves`` the prediction reads the actions' changes too, and line 8
        feeds it back low-passed, in holds (:mod:`.move_plan`).  Default ``None``: 1 with
        ``future_moves``, 0.5 where RLS tracks with a ``delay`` of at most
        :data:`~.defaults.SHORT_HORIZON`, else 0.  Given above 0 without ``delay`` it is
        refused: Algorithm 2 reads ``innovation``.
    integral_gain, integral_zone : float
        Integral action (not in the paper): the tick is run on ``r + z`` in place of ``r``,
        and after warm-up ``z += integral_gain (r[k] - y[k])`` on each tick whose error is
        below ``integral_zone`` in every channel (normalised units; ``r[k]`` the reference shown
        ``preview`` ticks before), so transients never wind it up
        (:mod:`~ideomotor_ctrl.controllers.idrnn.integral`).  Default ``None``: 0.03 where RLS
        tracks with Algorithm 2 or 3 (``studies/control_tasks/integral_action.md``), else 0
        (off); zone 0.005.
    surprise_ratio, surprise_ticks, surprise_hold : float, int, int
        Acting on line 8's target after a surprise (not in the paper): after warm-up, when the
        perception's squared error on ``y[k]`` exceeds ``surprise_ratio`` times its running
        mean and the reference has held still ``surprise_hold`` ticks, the action of that tick
        and the next ``surprise_ticks - 1`` is line 8's motor target itself
        (:mod:`~ideomotor_ctrl.controllers.idrnn.surprise`).  Default ``None``: 100 where RLS
        tracks with Algorithm 2 (``studies/control_tasks/surprise_action.md``), else 0 (off);
        5 ticks; a hold of 10 ticks.  Not through a dead time.

    Examples
    --------
    >>> IDRNNConfig(n_r=50).n_r
    50
    >>> IDRNNConfig(alpha=2.0)
    Traceback (most recent call last):
    ...
    ValueError: alpha=2.0 is out of range: allowed [0.0, 1.0]
    """

    delay: int = 0
    dead_time: int = 0
    n_y: int = 1
    n_u: int = 1
    controlled: tuple[int, ...] | None = None
    learn: bool = True
    n_r: int = 100
    sigma: float | None = None
    kappa: float | None = None
    gamma: float | None = None
    leak: float = 1.0
    tau: float | None = None
    bias: float = 0.01
    alpha: float | None = None
    eta: float = 1.0
    lambda_p: float | None = None
    lambda_a: float = 0.9
    lambda_f: float | None = None
    mu_p: float | None = None
    mu_a: float | None = None
    mu_f: float | None = None
    p_a_trace_max: float = 1e10
    reservoir_scale: str = "sqrt_n"
    motor_target: str = "derivation"
    regularizer: str = "safe"
    symmetrize: bool = True
    pr_init_std: float = 1.0
    u_min: Limit = -math.inf
    u_max: Limit = math.inf
    u_start: Limit = 10.0
    widen_after: int = 50
    du_max: Limit = math.inf
    innovation: float | None = None
    warmup: int = 500
    babble_amplitude: float = 1.0
    babble_coefficient: float = 0.9
    preview: int | None = None
    p_reset: bool = True
    regularize_every: int = 10
    diagnostics: int = field(default=0)
    learning: str = "rls"
    lms_rate_p: float = 0.1
    lms_rate_a: float = 0.01
    motor_from_perception: bool | None = None
    motor_goal: str = "track"
    reward_index: int | None = None
    reward_step: float = 1.0
    motor_damping: float = 0.0
    motor_from_goal: bool | None = None
    future_from_perception: bool | None = None
    future_moves: bool | None = None
    scaled_weight: float | None = None
    offset_walk: float | None = None
    trajectory_pole: float = 0.0
    future_innovation: float | None = None
    integral_gain: float | None = None
    integral_zone: float = 0.005
    surprise_ratio: float | None = None
    surprise_ticks: int = 5
    surprise_hold: int = 10

    def __post_init__(self) -> None:
        for name, value in self._given(_INTS):
            low = _INTS[name]
            if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
                raise TypeError(f"{name}={value!r} must be an integer")
            object.__setattr__(self, name, check_int(name, value, low=low))
        for name, value in self._given(_REALS):
            low, high, low_open, high_open, allow_inf = _REALS[name]
            if not _is_real(value):
                raise TypeError(f"{name}={value!r} must be a real number")
            object.__setattr__(self, name, check_real(name, value, low=low, high=high,
                                                      low_open=low_open, high_open=high_open,
                                                      allow_inf=allow_inf))
        for name, value in self._given(_BOOLS):
            if not isinstance(value, bool | np.bool_):
                raise TypeError(f"{name}={value!r} must be True or False")
            object.__setattr__(self, name, bool(value))
        for name, choices in _CHOICES.items():
            value = getattr(self, name)
            if not isinstance(value, str):
                raise TypeError(f"{name}={value!r} must be a string: one of {list(choices)}")
            check_choice(name, value, choices)
        self._check_reward()
        self._check_controlled()
        for name in ("u_min", "u_max", "u_start", "du_max"):
            object.__setattr__(self, name, _limit(name, getattr(self, name), self.n_u,
                                                  positive=name in ("u_start", "du_max")))
        if np.any(np.asarray(self.u_min) >= np.asarray(self.u_max)):
            raise ValueError(f"u_min={self.u_min!r} must be below u_max={self.u_max!r}")
        if self.dead_time and self.delay:
            raise ValueError(f"dead_time={self.dead_time} runs Algorithm 2 through the plant's "
                             f"dead time: it needs delay=0, got delay={self.delay}")
        self._check_extensions()

    def _given(self, names) -> list[tuple[str, object]]:
        """``(name, value)`` of ``names`` but the ``None`` that :meth:`resolved` fills."""
        return [(n, v) for n in names
                if (v := getattr(self, n)) is not None or n not in RESOLVED_LATE]

    def _check_extensions(self) -> None:
        """The LMS steps' range under NLMS, the fully connected variant's algorithm, and each
        innovation with the algorithm that reads it."""
        if self.delay and self.innovation:  # Algorithm 3 reads future_innovation
            raise ValueError(f"innovation={self.innovation!r} is read by Algorithm 2 only: with "
                             f"delay={self.delay!r} (Algorithm 3) give future_innovation")
        if self.future_innovation and not self.delay:  # Algorithm 2 reads innovation
            raise ValueError(f"future_innovation={self.future_innovation!r} is read by "
                             "Algorithm 3 only: give delay (Algorithm 3), or innovation for "
                             "Algorithm 2")
        if self.future_moves and not (self.delay and self.learning == "rls"):
            raise ValueError(f"future_moves=True is Algorithm 3's future read-out learned by RLS: "
                             f"it needs delay > 0 and learning='rls', got delay={self.delay!r}, "
                             f"learning={self.learning!r}")
        if self.surprise_ratio and self.dead_time:
            raise ValueError(f"surprise_ratio={self.surprise_ratio!r} needs dead_time=0, got "
                             f"dead_time={self.dead_time}: the perception's error on y[k] is "
                             "read from line 11's reservoir, which a dead time rolls past")
        if self.learning == "nlms":
            for name in ("lms_rate_p", "lms_rate_a"):
                check_real(name, getattr(self, name), low=0.0, high=2.0, low_open=True,
                           high_open=True)
        if self.motor_from_perception and self.dead_time:
            raise ValueError(f"motor_from_perception=True needs dead_time=0, got dead_time="
                             f"{self.dead_time}: the perception the action would read through "
                             f"a dead time is not defined; use delay (Algorithm 3) instead")
        if self.motor_from_goal and self.motor_from_perception is False:
            raise ValueError("motor_from_goal=True needs motor_from_perception=True: the goal "
                             "is read by the fully connected variant's motor area")

    def _check_reward(self) -> None:
        """The reward form's fields: ``reward_index`` a stimulus, given with the reward form
        only; ``controlled``, if given, the reward alone (:meth:`resolved` fills both)."""
        idx = self.reward_index
        if self.motor_goal == "track":
            if idx is not None:
                raise ValueError(f"reward_index={idx!r} is for motor_goal='reward': with "
                                 f"motor_goal='track' leave it None")
            return
        if idx is not None:
            if isinstance(idx, bool | np.bool_) or not isinstance(idx, int | np.integer):
                raise TypeError(f"reward_index={idx!r} must be an integer")
            idx = check_int("reward_index", idx, low=0, high=self.n_y - 1)
            object.__setattr__(self, "reward_index", idx)
        ctl = self.controlled
        want = (self.n_y - 1 if idx is None else idx,)
        if ctl is not None and tuple(np.asarray(ctl).ravel().tolist()) != want:
            raise ValueError(f"controlled={ctl!r} with motor_goal='reward': motor learning "
                             f"raises the reward, stimulus {want[0]}; leave controlled None or "
                             f"give {want}")

    def _check_controlled(self) -> None:
        ctl = self.controlled
        if ctl is None:
            return
        items = np.asarray(ctl, dtype=object).ravel() if isinstance(ctl, np.ndarray) else ctl
        out = check_indices("controlled", items, size=self.n_y)
        if not out:
            raise ValueError(f"controlled={ctl!r} must name at least one output: indices in "
                             f"[0, {self.n_y - 1}]")
        object.__setattr__(self, "controlled", out)

    @property
    def algorithm(self) -> str:
        """The :data:`~.defaults.BY_ALGORITHM` key: ``"delayed"``, ``"dead-time"`` or
        ``"instantaneous"``.

        Examples
        --------
        >>> IDRNNConfig(dead_time=50).algorithm, IDRNNConfig(delay=5).algorithm
        ('dead-time', 'delayed')
        """
        if self.delay:
            return "delayed"
        return "dead-time" if self.dead_time else "instantaneous"

    def replace(self, **changes) -> IDRNNConfig:
        """A copy with ``changes`` (validated); an unknown name is a TypeError.

        Examples
        --------
        >>> IDRNNConfig().replace(n_r=20).n_r
        20
        """
        unknown = set(changes) - set(field_names())
        if unknown:
            raise TypeError(f"IDRNNConfig got unknown parameters {sorted(unknown)}: allowed "
                            f"{field_names()}")
        return dataclasses.replace(self, **changes)

    def resolved(self) -> IDRNNConfig:
        """This configuration with no ``None`` left (:func:`~.defaults.resolve`).

        Examples
        --------
        >>> IDRNNConfig(dead_time=50).resolved().alpha, IDRNNConfig().resolved().alpha
        (0.0, 0.5)
        """
        return resolve(self)

    def as_dict(self) -> dict:
        """The fields as a plain dict (JSON-friendly: tuples as lists).

        Examples
        --------
        >>> IDRNNConfig().as_dict()["warmup"]
        500
        """
        return {f.name: list(v) if isinstance(v := getattr(self, f.name), tuple) else v
                for f in dataclasses.fields(self)}


def field_names() -> list[str]:
    """The names of :class:`IDRNNConfig`'s fields, in order.

    Examples
    --------
    >>> field_names()[:3]
    ['delay', 'dead_time', 'n_y']
    """
    return [f.name for f in dataclasses.fields(IDRNNConfig)]
