"""The values the ``None`` fields of an IDRNN's configuration take: by algorithm, by horizon and
by learning rule (why each: ``docs/idrnn-defaults.md``).

Examples
--------
>>> from ideomotor_ctrl.controllers.idrnn.config import IDRNNConfig
>>> cfg = resolve(IDRNNConfig(delay=5))
>>> cfg.tau, cfg.future_from_perception, cfg.mu_f
(0.15, True, 0.0001)
>>> resolve(IDRNNConfig(delay=20)).tau, resolve(IDRNNConfig()).innovation
(0.1, 1.0)
>>> resolve(IDRNNConfig(delay=20)).future_moves, resolve(IDRNNConfig(delay=5)).future_moves
(True, False)
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .config import IDRNNConfig

_PERCEPTION = {"alpha": 0.5, "lambda_p": 0.99}  # the paper's
_INSTANTANEOUS = {"kappa": 0.3, "gamma": 0.3, "sigma": 1.0, "tau": 0.15}
_FULLY_CONNECTED = {"motor_from_perception": True}  # not through a dead time: undefined there

#: The value each ``None`` field of a preset takes, by algorithm: Algorithm 2
#: (``"instantaneous"``), Algorithm 3 (``"delayed"``, ``delay > 0``) and Algorithm 2 through a
#: dead time (``"dead-time"``, ``dead_time > 0``).  Why: ``docs/idrnn-defaults.md``.
BY_ALGORITHM: dict[str, dict[str, float | bool]] = {
    "instantaneous": (_INSTANTANEOUS | _PERCEPTION | _FULLY_CONNECTED
                      | {"motor_from_goal": True, "future_from_perception": False}),
    "delayed": ({"kappa": 0.1, "gamma": 0.1, "sigma": 0.8, "tau": 0.1} | _PERCEPTION
                | _FULLY_CONNECTED | {"motor_from_goal": False}),
    "dead-time": _INSTANTANEOUS | {"gamma": 3.0, "alpha": 0.0, "lambda_p": 0.995,
                                   "motor_from_perception": False, "motor_from_goal": False,
                                   "future_from_perception": False},
}

#: The integral action's gain per tick where RLS tracks with Algorithm 2 or 3 (its zone: the
#: field's default, 0.005; studies/control_tasks/integral_action.md).
INTEGRAL_GAIN = 0.03

#: The ratio of a surprise where RLS tracks with Algorithm 2 (its ticks and hold: the fields'
#: defaults, 5 and 10; studies/control_tasks/surprise_action.md).
SURPRISE_RATIO = 100.0

#: Algorithm 3's ``future_innovation`` with ``future_moves``: line 8 feeds back all of the
#: output disturbance, low-passed, in holds (module .move_plan;
#: studies/control_tasks/future_moves.md).
FUTURE_MOVES_INNOVATION = 1.0

#: ``lambda_f`` with ``future_moves``: the open-loop predictor's memory once the loop has run
#: (module .move_plan; studies/control_tasks/future_moves.md).
FUTURE_MOVES_LAMBDA_F = 0.997

#: ``scaled_weight`` with ``future_moves``: a regressor weighted by ``s`` has ``s^2`` times the
#: prior variance of its weight and ``1 / s^2`` times its regularisation, so the fit leans on the
#: scaled moves only where the data ask (studies/control_tasks/scaled_weight_seeds.md; at 1
#: ``rnn-delayed`` at ``delta`` 55 lost draws, studies/control_tasks/scaled_moves.md).
SCALED_WEIGHT = 0.1

#: ``offset_walk`` with ``future_moves``: the variance the output's offset gains in ``P_f`` each
#: tick the disturbance stands out in a hold (module .move_plan;
#: studies/control_tasks/output_offset.md).
OFFSET_WALK = 1.0

#: The longest ``delay`` of a short horizon, where Algorithm 3 runs by default at Algorithm 2's
#: ``tau`` (``studies/control_tasks/line8_gains.md``) and its future read-out reads the
#: perception, regularised by ``mu_f`` 1e-4 (``studies/control_tasks/short_horizon.md``).
SHORT_HORIZON = 10


def resolve(cfg: IDRNNConfig) -> IDRNNConfig:
    """``cfg`` with no ``None`` left: :data:`BY_ALGORITHM`'s values for its algorithm, and where
    RLS tracks the fully connected variant, Algorithm 2's ``innovation`` 1 (Algorithm 3's 0: it
    reads ``future_innovation``), the integral action (not through a dead time), the action
    after a surprise (Algorithm 2), the short horizon's ``tau``, future read-out and ``mu_f``
    and, beyond it, ``future_moves``; ``mu_p`` 1e-7 and ``mu_a`` 1e-4
    (the reward form's 1e-10), ``lambda_f = lambda_p`` (with ``future_moves``
    :data:`FUTURE_MOVES_LAMBDA_F`), ``scaled_weight`` :data:`SCALED_WEIGHT` and
    ``offset_walk`` :data:`OFFSET_WALK` with ``future_moves`` (else 0), ``preview = delay +
    dead_time``; the reward form's ``reward_index`` (``n_y - 1``) and ``controlled =
    (reward_index,)``.

    Examples
    --------
    >>> from ideomotor_ctrl.controllers.idrnn.config import IDRNNConfig
    >>> resolve(IDRNNConfig(dead_time=50)).alpha, resolve(IDRNNConfig()).alpha
    (0.0, 0.5)
    """
    fill = {k: v for k, v in BY_ALGORITHM[cfg.algorithm].items() if getattr(cfg, k) is None}
    tracks = cfg.learning == "rls" and cfg.motor_goal == "track"
    if cfg.future_moves is None:  # studies/control_tasks/future_moves.md
        fill["future_moves"] = tracks and cfg.delay > SHORT_HORIZON and not cfg.dead_time
    moves = fill.get("future_moves", cfg.future_moves)
    if cfg.motor_from_perception is None and not tracks:
        fill["motor_from_perception"] = False  # fully connected where measured: RLS tracking
    short_horizon = 0 < cfg.delay <= SHORT_HORIZON
    short = tracks and short_horizon
    if cfg.future_from_perception is None:  # measured with RLS tracking only
        fill["future_from_perception"] = short
    if cfg.tau is None and short:  # studies/control_tasks/line8_gains.md
        fill["tau"] = _INSTANTANEOUS["tau"]
    if cfg.innovation is None:  # studies/control_tasks/line8_gains.md; Algorithm 3 has its own
        fill["innovation"] = (1.0 if tracks and cfg.algorithm == "instantaneous" else
                              0.0 if cfg.algorithm == "delayed" else 0.5)
    if cfg.integral_gain is None:  # studies/control_tasks/integral_action.md (and, through a
        # dead time, dead_time_form.md)
        fill["integral_gain"] = INTEGRAL_GAIN if tracks and not cfg.dead_time else 0.0
    if cfg.surprise_ratio is None:  # studies/control_tasks/surprise_action.md
        fill["surprise_ratio"] = (SURPRISE_RATIO if tracks and cfg.algorithm == "instantaneous"
                                  else 0.0)
    if cfg.future_innovation is None:  # studies/control_tasks/future_innovation.md and, with
        # future_moves, future_moves.md
        fill["future_innovation"] = (FUTURE_MOVES_INNOVATION if moves
                                     else 0.5 if short else 0.0)
    if cfg.motor_from_goal is None:
        fill["motor_from_goal"] = bool(fill.get("motor_from_goal", False)
                                       and fill.get("motor_from_perception",
                                                    cfg.motor_from_perception))
    cfg = dataclasses.replace(cfg, **fill) if fill else cfg
    late = {}
    reward = cfg.motor_goal == "reward"  # the reward form's steps were chosen at 1e-10
    if cfg.mu_p is None:  # studies/control_tasks/mu_perception.md
        late["mu_p"] = 1e-10 if reward else 1e-7
    if cfg.lambda_f is None:  # with future_moves: studies/control_tasks/future_moves.md
        late["lambda_f"] = FUTURE_MOVES_LAMBDA_F if cfg.future_moves else cfg.lambda_p
    if cfg.mu_f is None:  # studies/control_tasks/short_horizon.md
        late["mu_f"] = 1e-4 if cfg.future_from_perception and short_horizon else 1e-3
    # studies/control_tasks/scaled_weight_seeds.md and output_offset.md
    for name, value in (("scaled_weight", SCALED_WEIGHT), ("offset_walk", OFFSET_WALK)):
        given = getattr(cfg, name)
        if given is None:
            late[name] = value if cfg.future_moves else 0.0
        elif given and not cfg.future_moves:
            raise ValueError(f"{name}={given!r} is read by future_moves' future read-out, "
                             "which is off here: give future_moves=True (with delay and RLS), "
                             f"or give {name} 0 or None")
    if cfg.preview is None:
        late["preview"] = cfg.delay + cfg.dead_time
    if cfg.mu_a is None:  # studies/control_tasks/mu_with_goal.md
        late["mu_a"] = 1e-10 if reward else 1e-4
    if reward:  # the reward is the one output motor learning drives
        idx = cfg.n_y - 1 if cfg.reward_index is None else cfg.reward_index
        late |= {"reward_index": idx, "controlled": (idx,)}
    return dataclasses.replace(cfg, **late) if late else cfg
