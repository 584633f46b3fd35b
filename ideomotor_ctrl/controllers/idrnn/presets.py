"""The IDRNN's two presets as values of :class:`~.config.IDRNNConfig`: the default (the best
measured, docs/idrnn-defaults.md) and the paper's Algorithms 2 and 3 as printed.

Examples
--------
>>> preset_config("default").resolved().tau, PRESETS["paper-literal"].sigma
(0.15, 1.5)
"""

from __future__ import annotations

import math

from .config import IDRNNConfig

#: The paper's Algorithms 2 and 3 as printed, with its parameters for the random networks.
PAPER_LITERAL = IDRNNConfig(
    sigma=1.5, kappa=0.1, gamma=0.1, tau=0.1, alpha=0.5, lambda_p=0.99, reservoir_scale="literal",
    motor_target="printed", symmetrize=False, regularizer="first-order", mu_p=1e-6, mu_a=1e-3,
    mu_f=1e-6, p_a_trace_max=math.inf, u_start=math.inf, widen_after=0, innovation=0.0,
    warmup=0, preview=0, p_reset=False, regularize_every=1, motor_from_perception=False,
    motor_from_goal=False, future_from_perception=False, future_moves=False, integral_gain=0.0,
    surprise_ratio=0.0)

#: The paper's network inside the default preset, for what stands for it (the network
#: ``initialise_from`` fits, benchmarks of the paper's algorithms): the action and the future
#: read from the reservoir alone, [15] fit in closed loop as printed.
PAPER_NETWORK = {"motor_from_perception": False, "future_from_perception": False,
                 "future_moves": False}

#: The presets: the default (the best measured, docs/idrnn-defaults.md) and the paper's.
PRESETS: dict[str, IDRNNConfig] = {"default": IDRNNConfig(), "paper-literal": PAPER_LITERAL}


def preset_config(preset: str) -> IDRNNConfig:
    """The preset named ``preset``; a TypeError or ValueError naming it otherwise.

    Examples
    --------
    >>> preset_config("paper-literal").sigma
    1.5
    """
    if not isinstance(preset, str):
        raise TypeError(f"preset={preset!r} must be a string: one of {list(PRESETS)}")
    if preset not in PRESETS:
        raise ValueError(f"preset={preset!r} is not allowed: choose one of {list(PRESETS)}")
    return PRESETS[preset]


def through_dead_time(given, dead_time: int, preset: str = "default") -> bool:
    """Whether an IDRNN of ``preset`` given the parameter names ``given`` runs Algorithm 2
    through a plant's ``dead_time``: the default preset does unless ``given`` chooses the
    algorithm (``delay`` or ``dead_time``); the paper-literal preset never does.

    Examples
    --------
    >>> through_dead_time({}, 50), through_dead_time({"delay": 55}, 50), through_dead_time({}, 0)
    (True, False, False)
    """
    return bool(dead_time) and preset == "default" and not ({"delay", "dead_time"} & set(given))
