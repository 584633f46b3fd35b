"""Deprecated name of :mod:`ideomotor_ctrl.procedures.pid_tuning` (tuning runs closed loops, a
floor above the controllers).  Kept while ``experiments/paper_random.py`` imports it; import
from :mod:`ideomotor_ctrl.procedures.pid_tuning` instead.

Examples
--------
>>> from ideomotor_ctrl.procedures import pid_tuning
>>> pid_tuning.RULES["ziegler-nichols"]
(0.6, 0.5, 0.125)
"""

from __future__ import annotations

import warnings

from ..procedures.pid_tuning import (
    RULES,
    TuningResult,
    closed_loop_cost,
    optimize_tuning,
    relay_autotune,
    scalar_limits,
)

normalised_limits = scalar_limits  # the old name of the scalar limits

warnings.warn("ideomotor_ctrl.controllers.pid_tuning is deprecated: import from "
              "ideomotor_ctrl.procedures.pid_tuning", DeprecationWarning, stacklevel=2)

__all__ = ["RULES", "TuningResult", "closed_loop_cost", "normalised_limits", "optimize_tuning",
           "relay_autotune", "scalar_limits"]
