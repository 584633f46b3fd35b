"""Decentralised PID control of a two-input two-output plant: one
:class:`~ideomotor_ctrl.controllers.pid.PID` per action, each closed on the output it is
paired with.

With the pairing ``(j0, j1)`` action ``u[i]`` is the PID of loop ``i`` on ``y[j_i]`` and
``r[j_i]``: ``(0, 1)`` is the diagonal pairing, ``(1, 0)`` the crossed one (for the
quadruple tank's non-minimum-phase setting the relative gain of the diagonal pairing is
negative, and the crossed one is the one to use; Johansson 2000, section on decentralised
control).  The loops do not know of each other (decentralised control, Skogestad and
Postlethwaite, *Multivariable Feedback Control*, 2005, section 10.6): each is the package's
PID, unchanged.  Tuning: :func:`~ideomotor_ctrl.procedures.pair_tuning.relay_autotune_pair`.

Examples
--------
>>> import numpy as np, ideomotor_ctrl as ic
>>> pair = PIDPair([ic.PID(kp=1.0), ic.PID(kp=2.0)], pairing=(1, 0))
>>> pair.step(np.array([0.0, 0.5]), np.array([1.0, 1.0])).tolist()
[0.5, 2.0]
"""

from __future__ import annotations

import numpy as np

from ..state import StateVector
from ..validation import check_indices, check_vector
from .base import ControllerFault, StatefulController
from .pid import PID


class PIDPair(StatefulController):
    """Two PIDs, loop ``i`` giving action ``u[i]`` from ``y[pairing[i]]`` and
    ``r[pairing[i]]``.

    Parameters
    ----------
    loops : sequence of two PID
        The loops' controllers, in the order of the actions (copied: the pair owns its state).
    pairing : pair of int
        The output each action is paired with, a permutation of ``(0, 1)``; default diagonal.
    seed : optional
        Unused (deterministic); accepted for the registry.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> PIDPair([ic.PID(), ic.PID()]).pairing
    (0, 1)
    """

    n_y = 2
    n_u = 2
    n_ref = 2
    preview = 0
    checkpoint_seed = False

    def __init__(self, loops, pairing=(0, 1), *, seed=None):
        loops = list(loops)
        if len(loops) != 2 or not all(isinstance(p, PID) for p in loops):
            raise ValueError(f"loops={loops!r} must be two PID controllers, one per action")
        pairing = check_indices("pairing", pairing, size=2)
        if sorted(pairing) != [0, 1]:
            raise ValueError(f"pairing={pairing!r} must be a permutation of (0, 1): each output "
                             "paired with one action")
        self.pairing = tuple(int(j) for j in pairing)
        self.loops = tuple(p.frozen() for p in loops)  # copies with the same state
        self.seed = seed
        size = self.loops[0].state.flat.size
        self.state = StateVector({"loop0": (size,), "loop1": (size,)})
        for part, pid in zip(self._parts, self.loops, strict=True):
            part[...] = pid.state.flat
        self._signals: dict[str, np.ndarray] = {}

    @property
    def _parts(self) -> tuple[np.ndarray, np.ndarray]:
        """Each loop's part of the state (views of ``state.flat``, also in a deep copy)."""
        return self.state.loop0, self.state.loop1

    @property
    def params(self) -> dict:
        """The pairing and each loop's parameters (to record beside results)."""
        return {"pairing": list(self.pairing), "loops": [p.params for p in self.loops]}

    def reset(self) -> None:
        """Both loops back to zero integral and derivative memory."""
        for part, pid in zip(self._parts, self.loops, strict=True):
            pid.reset()
            part[...] = pid.state.flat
        self._signals = {}

    def _inputs(self, y, r) -> tuple[np.ndarray, np.ndarray]:
        y = check_vector(y, 2, "y", "PIDPair", "PIDPair is two-loop")
        r = check_vector(r, 2, "r", "PIDPair", "PIDPair is two-loop")
        return y, r

    def output(self, y, r) -> np.ndarray:
        """The action :meth:`step` would return for ``(y, r)``, the state unchanged."""
        y, r = self._inputs(y, r)
        u = np.empty(2)
        for i, (part, pid) in enumerate(zip(self._parts, self.loops, strict=True)):
            pid.state.flat[...] = part
            j = self.pairing[i]
            u[i] = pid.output(y[j : j + 1], r[j : j + 1])[0]
        return u

    def step(self, y, r) -> np.ndarray:
        """One tick of both loops: ``u[i]`` from ``y[pairing[i]]``, ``r[pairing[i]]``."""
        y, r = self._inputs(y, r)
        if not (np.isfinite(y).all() and np.isfinite(r).all()):
            raise ControllerFault(f"PIDPair got a non-finite input y={y}, r={r}")
        u = np.empty(2)
        signals: dict[str, list[float]] = {}
        for i, (part, pid) in enumerate(zip(self._parts, self.loops, strict=True)):
            pid.state.flat[...] = part
            j = self.pairing[i]
            u[i] = pid.step(y[j : j + 1], r[j : j + 1])[0]
            part[...] = pid.state.flat
            for name, value in pid.signals().items():
                signals.setdefault(name, []).append(float(value[0]))
        self._signals = {k: np.array(v) for k, v in signals.items()}
        return u

    def signals(self) -> dict[str, np.ndarray]:
        """The last tick's PID terms ``p``, ``i``, ``d``, ``v`` and ``saturated``, one entry
        per action."""
        return self._signals

    def frozen(self) -> PIDPair:
        """The pair does not learn: a copy with the same parameters and state."""
        twin = PIDPair(self.loops, self.pairing, seed=self.seed)
        twin.set_state(self.get_state())
        return twin

    def __repr__(self) -> str:
        gains = ", ".join(f"u{i}<-y{j}: kp={p.kp:.3g} ki={p.ki:.3g} kd={p.kd:.3g}"
                          for i, (j, p) in enumerate(zip(self.pairing, self.loops, strict=True)))
        return f"PIDPair({gains})"


__all__ = ["PIDPair"]
