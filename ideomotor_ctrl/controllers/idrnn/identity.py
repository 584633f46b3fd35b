"""What identifies an IDRNN's configuration: the parameters a run's key and a checkpoint's
fingerprint are made of (:func:`identifying_params`).

Examples
--------
>>> from ideomotor_ctrl.controllers.idrnn.config import IDRNNConfig
>>> "integral_gain" in identifying_params(IDRNNConfig(integral_gain=0.0))
False
"""

from __future__ import annotations

from . import move_plan
from .config import IDRNNConfig

#: The fields added after the first run keys were made: left out of
#: :func:`identifying_params` where they change nothing, so every earlier run keeps its key.
EXTENSION_FIELDS = ("learning", "lms_rate_p", "lms_rate_a", "motor_from_perception",
                    "motor_goal", "reward_index", "reward_step", "motor_damping",
                    "motor_from_goal", "future_from_perception", "trajectory_pole",
                    "future_innovation", "integral_gain", "integral_zone", "surprise_ratio",
                    "surprise_ticks", "surprise_hold", "future_moves", "scaled_weight",
                    "offset_walk")

def identifying_params(cfg: IDRNNConfig) -> dict:
    """:meth:`IDRNNConfig.as_dict` without the :data:`EXTENSION_FIELDS` that change nothing:
    ``learning`` and ``motor_from_perception`` at their defaults, the LMS steps under RLS, the
    reward form's fields while tracking, ``motor_damping`` and ``trajectory_pole`` at 0,
    ``future_from_perception`` and ``future_innovation`` off or without ``delay``,
    ``future_moves`` off, the integral action and the surprise's action off; with
    ``future_moves``, also ``move_plan``, the constants of :mod:`.move_plan`, which fix a run's
    numbers as the parameters do, and there ``offset_walk`` and a ``scaled_weight`` above 0
    (constants of it until they became parameters, so every earlier key stays).  The
    parameters a run's key and a checkpoint's fingerprint are made of.

    Examples
    --------
    >>> "learning" in identifying_params(IDRNNConfig())
    False
    >>> sorted(set(identifying_params(IDRNNConfig(learning="lms"))) & set(EXTENSION_FIELDS))
    ['learning', 'lms_rate_a', 'lms_rate_p']
    >>> "reward_step" in identifying_params(IDRNNConfig())
    False
    >>> identifying_params(IDRNNConfig(motor_damping=0.1))["motor_damping"]
    0.1
    >>> plan = identifying_params(IDRNNConfig(delay=20, future_moves=True).resolved())["move_plan"]
    >>> sorted(plan)[:5]
    ['action_mean_pole', 'changes', 'forgetting', 'innovation_filter', 'innovation_hold']
    >>> sorted(plan)[5:9]
    ['offset_prior', 'offset_surprise', 'offset_walk', 'power_pole']
    >>> sorted(plan)[9:]
    ['prior', 'scaled_weight', 'short_memory_ticks']
    """
    unused = {"learning", "lms_rate_p", "lms_rate_a"} if cfg.learning == "rls" else set()
    if not cfg.motor_from_perception:
        unused.add("motor_from_perception")
    if not cfg.motor_from_goal:
        unused.add("motor_from_goal")
    if cfg.motor_goal == "track":
        unused |= {"motor_goal", "reward_index", "reward_step"}
    if cfg.motor_damping == 0.0:
        unused.add("motor_damping")
    if cfg.trajectory_pole == 0.0:
        unused.add("trajectory_pole")
    if not (cfg.future_innovation and cfg.delay):
        unused.add("future_innovation")
    if not (cfg.future_from_perception and cfg.delay):
        unused.add("future_from_perception")
    if not cfg.future_moves:
        unused.add("future_moves")
    if not (cfg.integral_gain and cfg.learn):
        unused |= {"integral_gain", "integral_zone"}
    if not (cfg.surprise_ratio and cfg.learn):
        unused |= {"surprise_ratio", "surprise_ticks", "surprise_hold"}
    unused |= {"scaled_weight", "offset_walk"}  # in move_plan, below
    out = {k: v for k, v in cfg.as_dict().items() if k not in unused}
    if cfg.future_moves:
        out["move_plan"] = {"changes": move_plan.CHANGES, "forgetting": move_plan.FORGETTING,
                            "prior": move_plan.PRIOR,
                            "innovation_filter": move_plan.INNOVATION_FILTER,
                            "innovation_hold": move_plan.INNOVATION_HOLD,
                            "short_memory_ticks": move_plan.SHORT_MEMORY_TICKS,
                            "offset_prior": move_plan.OFFSET_PRIOR,
                            "offset_walk": cfg.offset_walk,
                            "offset_surprise": move_plan.OFFSET_SURPRISE,
                            "power_pole": move_plan.POWER_POLE}
        if cfg.scaled_weight:
            out["move_plan"]["action_mean_pole"] = move_plan.ACTION_MEAN_POLE
            out["move_plan"]["scaled_weight"] = cfg.scaled_weight
    return out


__all__ = ["EXTENSION_FIELDS", "identifying_params"]
