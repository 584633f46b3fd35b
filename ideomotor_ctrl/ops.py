"""Array operations in which a plant's equations are written once, for numpy and for CasADi.

A plant writes its update and output functions against an ``ops`` namespace instead of calling
numpy directly.  :data:`NUMPY` evaluates them on arrays (simulation, python-control); the CasADi
namespace in :mod:`ideomotor_ctrl.plants.casadi_form` evaluates the very same code on symbols,
which gives model-based controllers (the NMPC) the plant's equations without a second copy.

Examples
--------
>>> import numpy as np
>>> from ideomotor_ctrl.ops import NUMPY as ops
>>> ops.matmul(np.eye(2), np.array([1.0, 2.0]))
array([1., 2.])
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

_SCALARS = (float, int, np.generic)


def _concat(parts):
    # np.atleast_1d of each part, with its two commonest cases (an array, a scalar) inline:
    # the plants' equations concatenate a few times a tick.
    return np.concatenate([p if type(p) is np.ndarray and p.ndim else
                           (p,) if isinstance(p, _SCALARS) else np.atleast_1d(p)
                           for p in parts])


def _clip(x, lo, hi):
    return np.minimum(np.maximum(x, lo), hi)


NUMPY = SimpleNamespace(
    name="numpy",
    matmul=np.dot,
    tanh=np.tanh,
    exp=np.exp,
    log=np.log,
    sqrt=np.sqrt,
    sin=np.sin,
    cos=np.cos,
    fmin=np.minimum,
    fmax=np.maximum,
    clip=_clip,
    concat=_concat,
    if_else=np.where,
    zeros=np.zeros,
)
"""The numpy evaluation of the plant-equation namespace."""
