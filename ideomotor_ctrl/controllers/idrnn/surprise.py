"""Acting on line 8's motor target after a surprise (not in the paper).

When the perception's squared error on ``y[k]`` jumps above ``ratio`` times its running mean
and the reference has held still ``hold`` ticks, the action of that tick and of the next
``ticks - 1`` is line 8's motor target itself, the model's one-step inverse, not the learned
read-out's.  A load at the plant's input surprises the perception, which knows the actions but
not the load; so can the swing of the action just after a set-point step, which the hold keeps
out (why and how well: ``docs/idrnn-defaults.md``).

The state holds ``[mean, left, held]``, the running mean of the squared error (a memory of
:data:`MEMORY`, started on the first tick after warm-up), the ticks the surprise still acts and
the ticks the reference has held still, and the last tick's reference.

Examples
--------
>>> import numpy as np
>>> memory, last = np.array([1e-4, 0.0, 60.0]), np.zeros(1)
>>> acts(memory, 0.5, ratio=100.0, hold=50), acts(memory, 1e-3, ratio=100.0, hold=50)
(True, False)
>>> commit(memory, 0.5, fired=True, ticks=5, first=False).round(6).tolist()
[0.005099, 4.0, 60.0]
>>> acts(memory, 0.0, ratio=100.0, hold=50)  # the next four ticks too
True
>>> held(memory, last, np.array([0.5]))[2].item()  # the reference moved: held 0 ticks
0.0
>>> acts(memory, 0.5, ratio=100.0, hold=50)  # a surprise still acting goes on
True
>>> acts(np.array([1e-4, 0.0, 0.0]), 0.5, ratio=100.0, hold=50)  # a new one must wait
False
"""

from __future__ import annotations

import numpy as np

#: The weight of the running mean's past per tick (a memory of about 100 ticks).
MEMORY = 0.99


def acts(memory: np.ndarray, error2: float, *, ratio: float, hold: int) -> bool:
    """Whether the surprise's action applies this tick: ticks are left of a surprise, or the
    reference has held still ``hold`` ticks and ``error2`` exceeds ``ratio`` times the running
    mean (``memory``: ``[mean, left, held]``)."""
    return bool(memory[1] > 0.0 or (memory[2] >= hold and error2 > ratio * memory[0]))


def commit(memory: np.ndarray, error2: float, *, fired: bool, ticks: int,
           first: bool) -> np.ndarray:
    """``memory`` after a tick, in place: the ticks left (``ticks - 1`` after a new surprise,
    one fewer after a tick it acted on), and the running mean with ``error2`` (``error2``
    itself on the ``first`` tick after warm-up); returns ``memory``."""
    if first:
        memory[0], memory[1] = error2, 0.0
        return memory
    left = memory[1]
    memory[1] = ticks - 1.0 if fired and left == 0.0 else (left - 1.0 if left > 0.0 else 0.0)
    memory[0] = MEMORY * memory[0] + (1.0 - MEMORY) * error2
    return memory


def held(memory: np.ndarray, last: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``memory``'s count of ticks the reference has held still, in place: one more where the
    reference ``r`` equals ``last``, the last tick's (then ``r``), else 0; returns ``memory``."""
    memory[2] = memory[2] + 1.0 if r.tolist() == last.tolist() else 0.0  # exact, two calls
    last[...] = r
    return memory


__all__ = ["MEMORY", "acts", "commit", "held"]
