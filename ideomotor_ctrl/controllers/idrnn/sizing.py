"""What an IDRNN is for a plant and what its state holds, without drawing any weight.

Examples
--------
>>> import ideomotor_ctrl as ic
>>> p = resolve_params({"delay": 20}, plant=ic.plants.make("heating-tank"))
>>> p["u_min"], p["tau"], p["preview"]
([-1.0], 0.1, 20)
"""

from __future__ import annotations

import math

import numpy as np

from ..base import (
    apparent_lag,
    declared_dead_time,
    inverse_response,
    measured_dead_time,
    normalised_limits,
    onset_ratio,
    step_differences,
    unstable_zero,
)
from . import move_plan
from .config import IDRNNConfig
from .identity import identifying_params
from .presets import preset_config, through_dead_time
from .variants import future_parts

#: Ticks of Algorithm 3's ``delay`` beyond the ticks before the plant's response goes the way it
#: settles (the paper's margin: ``delay`` 55 behind rnn-delayed's dead time of 50): beyond a
#: dead time the plant shows but does not declare, an inverse response's turn, or 0 for a slow
#: onset (``delay`` 5, the best of 5, 10 and 15 on the tuning tasks of
#: studies/control_tasks/slow_onset.md).
DEAD_TIME_MARGIN = 5
#: Below this :func:`~ideomotor_ctrl.protocols.onset_ratio` an action shows too little in the
#: next tick for line 8's one-step inverse (relative degree 2 or more, finely sampled: about
#: 0.01), and Algorithm 3 runs instead; 7 of 3000 tuning draws of the paper's random networks,
#: those of a tiny one-step gain, are below it (studies/control_tasks/slow_onset.md).
SLOW_ONSET = 0.02


def zero_horizon(zero: float) -> int:
    """Algorithm 3's ``delay`` for a plant whose step response shows a zero ``zero`` outside
    the unit circle and no turn (:func:`~ideomotor_ctrl.protocols.unstable_zero`): the ticks
    over which the zero's mode grows e-fold, ``ceil(1 / ln zero)`` (the better of it and 5 ticks
    more on the linear oscillator's tuning seeds, studies/control_tasks/zero_horizon.md).

    Examples
    --------
    >>> zero_horizon(1.045)  # the linear oscillator's
    23
    """
    return math.ceil(1.0 / math.log(zero))


def plant_params(plant, params: dict, preset: str = "default") -> dict:
    """``params`` for ``plant``: its sizes, its actuator limits where ``params`` give none, and
    the algorithm where the default preset is given neither ``delay`` nor ``dead_time``:
    Algorithm 2 through the dead time the plant declares
    (:func:`~ideomotor_ctrl.controllers.idrnn.through_dead_time`) where it dominates, Algorithm 3
    with ``delay`` :data:`DEAD_TIME_MARGIN` ticks beyond it where the plant's lag is longer
    (:func:`~ideomotor_ctrl.protocols.apparent_lag`: the fopdt plant), Algorithm 3 with ``delay``
    :data:`DEAD_TIME_MARGIN` ticks beyond a dead time it shows but does not declare
    (:func:`~ideomotor_ctrl.protocols.measured_dead_time`: the heating tank's pipe) or beyond
    the turn of an inverse response (:func:`~ideomotor_ctrl.protocols.inverse_response`: the
    non-minimum-phase plant), or with ``delay`` :data:`DEAD_TIME_MARGIN` where its action's
    onset is slow (:func:`~ideomotor_ctrl.protocols.onset_ratio` below :data:`SLOW_ONSET`:
    the second-order plants), Algorithm 3 with ``delay`` :func:`zero_horizon` where its step
    response shows a zero outside the unit circle but no turn
    (:func:`~ideomotor_ctrl.protocols.unstable_zero`: the linear oscillator), else Algorithm 2.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant_params(ic.plants.make("rnn-delayed"), {})["dead_time"]
    50
    >>> plant_params(ic.plants.make("fopdt"), {})["delay"]
    15
    >>> plant_params(ic.plants.make("heating-tank"), {})["delay"]
    17
    >>> plant_params(ic.plants.make("second-order"), {})["delay"]
    5
    >>> plant_params(ic.plants.make("non-minimum-phase"), {})["delay"]
    18
    >>> plant_params(ic.plants.make("linear-oscillator"), {})["delay"]
    23
    """
    lo, hi = normalised_limits(plant)
    out = dict(params)
    out.setdefault("u_min", tuple(np.asarray(lo, dtype=float).ravel().tolist()))
    out.setdefault("u_max", tuple(np.asarray(hi, dtype=float).ravel().tolist()))
    out["n_y"], out["n_u"] = plant.n_y, plant.n_u
    dead = declared_dead_time(plant)
    if through_dead_time(params, dead, preset):
        if apparent_lag(plant, dead_time=dead) > dead:  # lag-dominated: Algorithm 3 beyond it
            out["delay"] = dead + DEAD_TIME_MARGIN
        else:
            out["dead_time"] = dead
    elif not dead and preset == "default" and not ({"delay", "dead_time"} & set(params)):
        # a transport delay, an inverse response or a slow onset, which Algorithm 2's
        # one-step inverse cannot see past: Algorithm 3 beyond it
        seen = list(step_differences(plant, window=200))  # one experiment, two readings
        dead_shown = measured_dead_time(plant, differences=seen)
        turn = 0 if dead_shown else inverse_response(plant, differences=seen)
        # the onset from 10 ticks of its own: a level where the plant falls over within 200
        # ticks is skipped in ``seen``
        if dead_shown or turn or onset_ratio(plant) < SLOW_ONSET:
            out["delay"] = (dead_shown or turn) + DEAD_TIME_MARGIN
        elif zero := unstable_zero(plant, differences=seen):  # a zero outside, no turn seen
            out["delay"] = zero_horizon(zero)
    return out


def resolve_params(params: dict, *, plant=None) -> dict:
    """Every parameter, resolved, of ``IDRNN(**params)`` (``IDRNN.for_plant(plant,
    **params)`` with ``plant``), as :func:`~.identity.identifying_params`; ``preset`` and
    ``seed`` are read, not returned.

    Examples
    --------
    >>> resolve_params({"preset": "paper-literal"})["sigma"]
    1.5
    """
    params = dict(params)
    preset = params.pop("preset", "default")
    params.pop("seed", None)
    if plant is not None:
        params = plant_params(plant, params, preset)
    return identifying_params(preset_config(preset).replace(**params).resolved())


def state_layout(cfg: IDRNNConfig, *, widening: bool) -> dict[str, tuple[int, ...]]:
    """The parts of the state of an IDRNN of the resolved ``cfg`` and their shapes, in order:
    the activity ``v_r, v_p, v_a`` (and the actions on their way, ``pipeline``, through a dead
    time); learning, also the clock, read-outs (``W_ap`` in the fully connected variant), RLS
    matrices (none under LMS; ``P_a`` over ``[v_r; v_p]`` in the fully connected variant), the
    history of ``v_r`` for Algorithm 3 (with ``future_from_perception`` also ``W_fp``, ``P_f``
    over ``[v_r; v_p]`` and the history of ``v_p``; with ``future_moves`` also ``W_fu`` and the
    output's ``offset``, ``P_f`` over the actions' changes and a constant too, the history of
    the actions, and the plan of :mod:`.move_plan`) and the range in use where it widens
    (``widening``).

    Examples
    --------
    >>> list(state_layout(IDRNNConfig(n_r=3, learn=False), widening=False))
    ['v_r', 'v_p', 'v_a']
    """
    n, n_u = cfg.n_r, cfg.n_u
    q = cfg.n_y if cfg.controlled is None else len(cfg.controlled)
    layout = {"v_r": (n,), "v_p": (cfg.n_y,), "v_a": (n_u,)}
    if cfg.dead_time:  # the actions on their way, u[k-1-D] .. u[k-2] (v_a is u[k-1])
        layout["pipeline"] = (cfg.dead_time, n_u)
    if not cfg.learn:
        return layout
    layout |= {"tick": (), "W_pr": (cfg.n_y, n), "W_ar": (n_u, n)}
    if cfg.motor_from_perception:
        layout["W_ap"] = (n_u, cfg.n_y)
    if cfg.motor_from_goal:  # its weights, and the goal the previous action was read with
        layout |= {"W_ag": (n_u, q), "v_g": (q,)}
    fp = cfg.n_y if cfg.delay and cfg.future_from_perception else 0
    moves = cfg.delay * cfg.n_u if cfg.delay and cfg.future_moves else 0
    if cfg.delay:
        layout["W_fr"] = (q, n)
    if fp:
        layout["W_fp"] = (q, fp)
    if moves:  # the weights of the actions' changes and the output's offset (.move_plan)
        layout |= {"W_fu": (q, move_plan.move_rows(cfg) * cfg.n_u), "offset": (q,)}
    if cfg.learning == "rls":
        n_a = n + (cfg.n_y if cfg.motor_from_perception else 0) + (q if cfg.motor_from_goal
                                                                   else 0)
        layout |= {"P_p": (n, n), "P_a": (n_a, n_a)}
        if cfg.delay:  # over [15]'s stacked observation (.variants.future_parts)
            f = future_parts(cfg)[-1]
            layout["P_f"] = (f, f)
    if cfg.delay:
        layout["history"] = (cfg.delay + 1, n)
    if fp:
        layout["history_p"] = (cfg.delay + 1, fp)
    if moves:  # the actions u[k - delay - 1] .. u[k - 1], u[t] at row t % (delay + 1); the
        # moves the reference drives, their RLS matrix and the references (module .move_plan)
        g = move_plan.CHANGES * q
        layout |= {"history_u": (cfg.delay + 1, cfg.n_u), "W_ug": (moves, g), "P_g": (g, g),
                   "history_g": (move_plan.rows(cfg.delay), q)}
        if cfg.scaled_weight:  # the actions' running mean (.move_plan.action_scale)
            layout["action_mean"] = (cfg.n_u,)
        if cfg.future_innovation:  # the output disturbance, the ticks the reference held,
            # the running mean of the disturbance's square (.move_plan.walk_offset)
            layout |= {"innovation": (q,), "innovation_held": (), "disturbance_power": ()}
    if cfg.integral_gain:  # the sum of the small errors, the references on their way
        layout["integral"] = (q,)  # (module .integral)
        if cfg.preview:
            layout["integral_queue"] = (cfg.preview, q)
    if cfg.surprise_ratio and cfg.learn:  # mean, ticks left, ticks held; the last reference
        layout |= {"surprise": (3,), "surprise_reference": (q,)}
    if widening:  # the range in use, and ticks held at each limit
        layout |= {"u_low": (n_u,), "u_high": (n_u,), "u_held": (2, n_u)}
    return layout
