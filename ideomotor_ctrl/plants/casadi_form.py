"""The CasADi form of a plant, derived from the same equations as its numpy form.

A plant's :meth:`~ideomotor_ctrl.plants.base.Plant.update` and ``output`` take an ``ops``
namespace; evaluated with :data:`CASADI` on symbols they give CasADi expressions of the very same
code, so a model-based controller (the NMPC) predicts with the plant's own equations, limits
(the input clipping) included.  This module is the plants' CasADi adapter: nothing else in
``plants`` imports CasADi.

Examples
--------
>>> import numpy as np
>>> import ideomotor_ctrl as ic
>>> plant = ic.plants.make("linear-oscillator")
>>> F, H = casadi_functions(plant)
>>> x1 = np.array(F(plant.x0, [1.0])).ravel()
>>> np.allclose(x1, plant.update(plant.x0, [1.0]))
True
"""

from __future__ import annotations

from types import SimpleNamespace

import casadi as ca
import numpy as np


def _concat(parts):
    return ca.vertcat(*parts)


def _clip(x, lo, hi):
    return ca.fmin(ca.fmax(x, lo), hi)


CASADI = SimpleNamespace(
    name="casadi",
    matmul=ca.mtimes,
    tanh=ca.tanh,
    exp=ca.exp,
    log=ca.log,
    sqrt=ca.sqrt,
    sin=ca.sin,
    cos=ca.cos,
    fmin=ca.fmin,
    fmax=ca.fmax,
    clip=_clip,
    concat=_concat,
    if_else=ca.if_else,
    zeros=lambda n: ca.DM.zeros(n),
)
"""The CasADi evaluation of the plant-equation namespace (:mod:`ideomotor_ctrl.ops`)."""


def casadi_functions(plant, symbol=ca.SX) -> tuple[ca.Function, ca.Function]:
    """``F(x, u) -> x_next`` and ``H(x) -> y`` as CasADi functions of ``plant``'s equations.

    Parameters
    ----------
    plant : Plant
        Any plant of the package (its equations written against ``ops``).
    symbol : casadi.SX or casadi.MX
        Symbol type.

    Returns
    -------
    F, H : casadi.Function
    """
    if getattr(plant, "time_varying", False):
        raise TypeError(f"plant {plant.name!r} is time-varying: its equations read the time, "
                        "which F(x, u) and H(x) would freeze at t = 0")
    x = symbol.sym("x", plant.n_x)
    u = symbol.sym("u", plant.n_u)
    try:
        x_next = plant.update(x, u, ops=CASADI)
        y = plant.output(x, ops=CASADI)
    except Exception as exc:  # a plant whose equations are not written against ops
        raise TypeError(f"plant {plant.name!r} has no CasADi form: its equations could not be "
                        f"evaluated on CasADi symbols ({exc})") from exc
    F = ca.Function("F", [x, u], [x_next], ["x", "u"], ["x_next"])
    H = ca.Function("H", [x], [y], ["x"], ["y"])
    _check_against_numpy(plant, F, H)
    return F, H


def _check_against_numpy(plant, F, H) -> None:
    """The CasADi form must give the numpy form's numbers at the plant's initial state: a plant
    that converts symbols to floats evaluates to NaN on CasADi symbols instead of failing."""
    x0 = np.asarray(plant.x0, dtype=float)
    u = np.clip(plant.scaling.u_offset, plant.u_min, plant.u_max)
    pairs = [(F(x0, u).full().ravel(), np.asarray(plant.update(x0, u), dtype=float).ravel()),
             (H(x0).full().ravel(), np.asarray(plant.output(x0), dtype=float).ravel())]
    for cas, num in pairs:
        if cas.shape != num.shape or not np.allclose(cas, num, rtol=1e-9, atol=1e-9):
            raise TypeError(f"plant {plant.name!r} has no CasADi form: its equations evaluate "
                            "differently on CasADi symbols (they are not written against ops)")


class Evaluator:
    """A CasADi Function evaluated in place on numpy arrays (``Function.buffer``): each input
    and output is a preallocated vector of its nonzeros (column-major), so an evaluation
    converts nothing; the numbers are the Function's own.  An input may be given an array of
    the caller's (another Evaluator's output, say), read where it lies.

    A copy (``copy.deepcopy``, pickling) gets buffers of its own.

    Parameters
    ----------
    fn : casadi.Function
        The function.
    args : dict of int to ndarray, optional
        Input ``i`` read from the given float64 vector of its nonzeros (kept alive here).

    Examples
    --------
    >>> x = ca.SX.sym("x", 2)
    >>> f = Evaluator(ca.Function("f", [x], [2 * x, ca.sum1(x)]))
    >>> [r.tolist() for r in f(np.array([1.0, 3.0]))], f.status
    ([[2.0, 6.0], [4.0]], 0)
    >>> f.args[0][0] = 2.0  # set an input in place, then evaluate
    >>> f.evaluate()[1].tolist()
    [5.0]
    """

    def __init__(self, fn: ca.Function, args: dict | None = None):
        self.fn = fn
        self._setup(args or {})

    def _setup(self, given: dict) -> None:
        fn = self.fn
        self._buffer, self._eval = fn.buffer()
        self.args = [given[i] if i in given else np.zeros(fn.nnz_in(i))
                     for i in range(fn.n_in())]
        self.res = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
        for i, a in enumerate(self.args):
            if a.dtype != np.float64 or a.shape != (fn.nnz_in(i),) or not a.flags.c_contiguous:
                raise ValueError(f"args[{i}] of {fn.name()!r} must be a contiguous float64 "
                                 f"vector of {fn.nnz_in(i)} values, not {a.dtype} {a.shape}")
            self._buffer.set_arg(i, memoryview(a))
        for i, r in enumerate(self.res):
            self._buffer.set_res(i, memoryview(r))
        self.status = 0

    def __getstate__(self) -> dict:
        return {"fn": self.fn}

    def __setstate__(self, state: dict) -> None:
        self.fn = state["fn"]
        self._setup({})

    def evaluate(self) -> list[np.ndarray]:
        """Evaluate at the inputs as they are; the outputs' nonzeros (overwritten by the next
        evaluation).  ``status`` is the evaluation's return flag (nonzero: it failed)."""
        self._eval()
        self.status = self._buffer.ret()
        return self.res

    def __call__(self, *args) -> list[np.ndarray]:
        """Set the inputs (one per input: its nonzeros, or anything that broadcasts to them;
        ``None`` keeps an input as it is), then :meth:`evaluate`."""
        for a, v in zip(self.args, args, strict=True):
            if v is not None:
                a[...] = v
        return self.evaluate()

    def stats(self) -> dict:
        """The last evaluation's statistics (``Function.stats`` of its memory)."""
        return self._buffer.stats()


__all__ = ["CASADI", "Evaluator", "casadi_functions"]
