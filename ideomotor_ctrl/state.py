"""Explicit, saveable controller state: named arrays that are views into one flat vector.

A controller's whole state (network activity, learned weights, RLS matrices, counters) lives in
one float64 vector, so that a checkpoint is one copy, a resume is one assignment, and the
python-control adapter's state is exactly the controller's.

Examples
--------
>>> s = StateVector({"v": (3,), "P": (3, 3), "tick": ()})
>>> s.P[...] = 1.0
>>> s.flat.size, float(s.flat.sum())
(13, 9.0)
"""

from __future__ import annotations

import math

import numpy as np


class StateVector:
    """Named views into a single flat vector.

    Parameters
    ----------
    layout : dict of str to tuple
        Name and shape of each part, in order.  Each part is the attribute of its name (a
        view into :attr:`flat`); a shape ``()`` is a scalar, read and written as
        ``s.name[()]`` (in a hot loop) or with :meth:`get` and :meth:`set`.
    """

    def __init__(self, layout: dict[str, tuple[int, ...]]):
        self.layout = {k: tuple(v) for k, v in layout.items()}
        self.flat = np.zeros(sum(math.prod(s) for s in self.layout.values()))
        self._views: dict[str, np.ndarray] = {}
        self.slices: dict[str, slice] = {}
        start = 0
        for name, shape in self.layout.items():
            size = math.prod(shape)
            self.slices[name] = slice(start, start + size)
            self._views[name] = self.flat[start : start + size].reshape(shape)
            if not hasattr(type(self), name):
                setattr(self, name, self._views[name])  # plain attribute: fast in the hot loop
            start += size

    def get(self, name: str) -> float:
        """Value of a scalar part."""
        return float(self._views[name][()])

    def set(self, name: str, value: float) -> None:
        """Assign a scalar part."""
        self._views[name][()] = value

    def __deepcopy__(self, memo) -> StateVector:
        """A copy whose views are views of its own flat vector (``copy.deepcopy`` of a
        controller: numpy's deepcopy of the views alone would detach them from ``flat``)."""
        twin = StateVector(self.layout)
        twin.flat[...] = self.flat
        memo[id(self)] = twin
        return twin

    def __reduce__(self):
        """Pickle as the layout and the flat vector, so the views of the unpickled copy are
        views of its own flat vector (pickling the views would detach them from ``flat``)."""
        return (_from_flat, (self.layout, self.flat))

    def copy_from(self, flat) -> None:
        """Load a whole state (a checkpoint or python-control's state vector)."""
        flat = np.asarray(flat, dtype=float)
        if flat.shape != self.flat.shape:
            raise ValueError(f"state has shape {flat.shape}: expected {self.flat.shape}")
        self.flat[...] = flat

    def names(self) -> list[str]:
        """State names for python-control, one per entry (``"W_ar[0,3]"``)."""
        out = []
        for name, shape in self.layout.items():
            if shape == ():
                out.append(name)
            else:
                out.extend(f"{name}[{','.join(map(str, idx))}]" for idx in np.ndindex(*shape))
        return out


def _from_flat(layout: dict[str, tuple[int, ...]], flat: np.ndarray) -> StateVector:
    """A :class:`StateVector` of ``layout`` holding ``flat`` (what pickle rebuilds)."""
    state = StateVector(layout)
    state.flat[...] = flat
    return state
