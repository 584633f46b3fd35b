"""The dead-time form's roll through the plant's dead time (not in the paper): the activity
Algorithm 2's lines 8-9 and 16 run from when the action acts ``dead_time`` ticks late.

Examples
--------
>>> work = RollWorkspace(n_r=2, n_y=1, n_u=1, dead_time=3)
>>> work.inputs.shape
(4, 2)
"""

from __future__ import annotations

import numpy as np

from ...reservoir import Reservoir
from .steps import perception


class RollWorkspace:
    """Buffers of :func:`roll_through_dead_time` for a reservoir of ``n_r`` neurons, ``n_y``
    stimuli, ``n_u`` actions and a dead time of ``dead_time`` ticks, allocated once: ``inputs``
    holds the inputs of every step of the roll, a row a step (the stimuli, then the action on
    its way), and a last row for the last prediction."""

    def __init__(self, n_r: int, n_y: int, n_u: int, dead_time: int):
        self.inputs = np.empty((dead_time + 1, n_y + n_u))
        self.v_now, self.v = np.empty(n_r), np.empty(n_r)
        self.prediction, self.v_p = np.empty(n_y), np.empty(n_y)


def roll_through_dead_time(reservoir: Reservoir, v_r: np.ndarray, v_p: np.ndarray,
                           pipeline: np.ndarray, W_pr: np.ndarray, y: np.ndarray, *,
                           alpha: float, work: RollWorkspace | None = None,
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The dead-time form's activity: equation (1) on ``v_r`` with the action the plant acts on
    now (``pipeline[0]``), line 15 with ``y[k]``, then equation (1) again with each action on
    its way and the perception's own prediction as stimuli
    (:meth:`~ideomotor_ctrl.reservoir.Reservoir.roll`).

    Returns ``(v_rolled, v_p_rolled, v_now, prediction)``: the activity lines 8-9 and 16 run
    from, the reservoir of tick ``k`` and its prediction ``W_pr v_now`` of ``y[k]`` (arrays of
    ``work`` when given, overwritten by the next call).  Pure.

    Examples
    --------
    >>> import numpy as np
    >>> res = Reservoir(np.zeros((2, 2)), np.ones((2, 2)), tau=0.5, bias=0.0)
    >>> out = roll_through_dead_time(res, np.zeros(2), np.zeros(1), np.ones((2, 1)),
    ...                              np.ones((1, 2)), np.zeros(1), alpha=0.0)
    >>> [a.tolist() for a in out]
    [[1.25, 1.25], [2.5], [0.5, 0.5], [1.0]]
    """
    n, dead_time = v_p.size, pipeline.shape[0]
    if work is None:
        work = RollWorkspace(v_r.size, n, pipeline.shape[1], dead_time)
    inputs = work.inputs
    inputs[0, :n] = v_p
    inputs[:dead_time, n:] = pipeline
    # tick k's reservoir, its prediction W_pr v_now into inputs[1]
    v_now = reservoir.roll(v_r, inputs[:2], W_pr, out=work.v_now)
    stimuli, prediction = inputs[1, :n], work.prediction
    prediction[...] = stimuli
    perception(prediction, y, alpha=alpha, out=stimuli)
    v = reservoir.roll(v_now, inputs[1:], W_pr, out=work.v)  # through the actions on their way
    work.v_p[...] = inputs[dead_time, :n]
    return v, work.v_p, v_now, prediction
