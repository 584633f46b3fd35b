"""The IDRNN's opt-in diagnostic signals (``diagnostics = N > 0``).

Examples
--------
>>> from ideomotor_ctrl.controllers.idrnn import IDRNN
>>> ctrl = IDRNN(seed=0, diagnostics=10)
>>> _ = ctrl.step([0.0], [0.5])
>>> sorted(ctrl.signals())[:3]
['action_range', 'action_raw', 'motor_gain']
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .controller import IDRNN


def diagnose(ctrl: IDRNN, tick: int) -> None:
    """Add to ``ctrl``'s signals of the tick just run: ``motor_gain`` (``M`` flattened),
    ``action_raw`` (``W_ar v_r`` before the action limits), ``action_range`` (the range in use,
    low then high), ``reservoir`` (``v_r`` after the tick) and, learning by RLS, ``p_a_trace``,
    ``p_p_trace``, ``p_a_diag_ratio`` (largest over smallest diagonal entry of ``P_a``) and
    ``p_a_cond`` (``P_a``'s 2-norm condition number, O(n_r^3), every ``diagnostics`` ticks and
    held in between).

    Examples
    --------
    >>> from ideomotor_ctrl.controllers.idrnn import IDRNN
    >>> ctrl = IDRNN(seed=0, diagnostics=10)
    >>> _ = ctrl.step([0.0], [0.5])
    >>> float(ctrl.signals()["p_a_trace"][0])  # eta I over [v_r; v_p; r]: 100 + 1 + 1
    102.0
    """
    s, W = ctrl.state, ctrl._weights
    sig = ctrl._signals
    sig["motor_gain"] = ctrl.motor_gain().ravel()
    sig["action_raw"] = W.W_ar @ s.v_r
    if ctrl.motor_from_perception:  # the fully connected variant reads v_p too
        sig["action_raw"] += W.W_ap @ s.v_p
    if ctrl.motor_from_goal and ctrl.learn:  # and the goal it was shown
        sig["action_raw"] += W.W_ag @ s.v_g
    sig["action_range"] = np.concatenate(ctrl._bounds())
    sig["reservoir"] = s.v_r.copy()
    if not ctrl.learn or "P_a" not in s.layout:  # frozen, or LMS
        return
    d = np.diagonal(s.P_a)
    sig["p_a_trace"] = np.array([d.sum()])
    sig["p_a_diag_ratio"] = np.array([d.max() / d.min() if d.min() > 0 else math.inf])
    if tick % ctrl.diagnostics == 0:
        ctrl._cond = float(np.linalg.cond(s.P_a))
    sig["p_a_cond"] = np.array([ctrl._cond])
    sig["p_p_trace"] = np.array([s.P_p.trace()])
