"""The double reservoir architecture (DRA) of Waegeman, wyffels and Schrauwen (2012, TNNLS 23(10)).

The paper compares the IDRNN with it on the heating tank; its full text is not available here,
so this follows docs/plants.rst section 4.  Two reservoirs with the same fixed weights (drawn once,
shared), each the leaky tanh reservoir of the paper's equation (1)
(:class:`~ideomotor_ctrl.reservoir.Reservoir`), and one linear read-out ``W`` (``n_u x n_r``)
on the reservoir state ``v``:

- training reservoir, input ``[y[k - delta], y[k]]``: ``W v_t[k]`` learns by RLS with forgetting
  (:func:`~ideomotor_ctrl.rls.rls_step`, Algorithm 1) to output the action actually applied at
  ``k - delta``, after saturation: an inverse model (which action takes the plant from
  ``y[k - delta]`` to ``y[k]``);
- control reservoir, input ``[y[k], r[k + delta]]``: ``u[k] = W v_c[k]`` with the same read-out,
  i.e. the action that should take the plant from ``y[k]`` to ``r[k + delta]``.

The reference is needed ``delta`` ticks ahead: the controller declares ``preview = delta`` and
:func:`~ideomotor_ctrl.simulate.simulate` gives it ``r[k + delta]``.  ``delta`` must cover the
plant's dead time plus part of its response (docs/plants.rst section 4: on the heating tank
``delta = 10``, shorter than the 12 to 15-tick delay at low flows, latched the flow at a limit).

One tick ``k`` (order ours; the source is not available): store ``y[k]``; advance the training
reservoir with ``[y[k - delta], y[k]]``; once ``k >= delta``, one RLS step towards the applied
``u[k - delta]``; advance the control reservoir with ``[y[k], r[k + delta]]``; emit
``u[k] = clip(W v_c[k] (+ exploration noise), u_min, u_max)``.  The clipping is the controller's,
so that what it learns is what was applied: give it the plant's limits in normalised units
(:meth:`DRA.for_plant` does).  Before ``k = delta`` the training reservoir is fed ``y[0]`` as its
delayed input and nothing is learned.

Exploration comes from the untrained controller itself (the random initial read-out,
``readout_init_std``): with a zero read-out and no noise the action stays constant and the
inverse model learns nothing.  A small exploration noise (``noise_std`` during the first
``noise_ticks`` ticks, drawn once from the seed) is optional and off by default.

Parameters that the source does not give are the IDRNN's ("The parameters for the DRA are
identical to that of the IDRNN", paper): reservoir size, scalings, leak, bias, ``eta``, the RLS
readings, taken from the IDRNN's default preset (:data:`~ideomotor_ctrl.controllers.idrnn.PRESETS`);
both input groups use the IDRNN's input std ``kappa``.  Where the IDRNN's value follows its
algorithm (``idrnn.BY_ALGORITHM``), the DRA takes Algorithm 3's ``kappa`` and Algorithm 2's
``sigma`` (screened) and ``tau`` (0.15: on the heating tank its median index was 1.57 against
2.44 at the paper's 0.1: ``comparisons/heating-tank/summary.csv`` at commits abd840c and
905fc5a).  ``delta``, ``lam`` and ``mu`` default to
the paper's heating-tank values (20, 0.9999, 1e-6).  With these values (docs/plants.rst
section 4) the DRA controls the tank quickly, then slowly deteriorates (mu = 1e-6 lets ``P`` grow
toward ``(1 - lambda) / mu`` and the read-out with it); ``mu = 1e-3`` removed that.

Examples
--------
>>> import ideomotor_ctrl as ic
>>> plant = ic.plants.make("heating-tank")
>>> ctrl = DRA.for_plant(plant, seed=0)
>>> ctrl.preview, ctrl.u_min.tolist(), ctrl.u_max.tolist()
(20, [-1.0], [1.0])
>>> run = ic.simulate(plant, ctrl, ic.targets.heating_tank_profile(), steps=200)
>>> run.status
'finished'
"""

from __future__ import annotations

import numpy as np

from .. import rls
from ..reservoir import SCALES, Reservoir
from ..seeding import generator
from ..state import StateVector
from ..validation import (
    all_finite,
    check_array,
    check_bool,
    check_choice,
    check_int,
    check_plant,
    check_real,
    check_vector,
)
from .base import ControllerFault, StatefulController, normalised_limits, warn_if_short_of_dead_time
from .idrnn.defaults import BY_ALGORITHM
from .idrnn.presets import PRESETS

_IDRNN = PRESETS["default"]

DEFAULTS = {
    "delay": 20,
    "lam": 0.9999,
    "mu": 1e-6,
    "n_r": _IDRNN.n_r,
    "sigma": BY_ALGORITHM["instantaneous"]["sigma"],  # 1.0, as screened
    "reservoir_scale": _IDRNN.reservoir_scale,
    "input_std": BY_ALGORITHM["delayed"]["kappa"],  # the delayed IDRNN's
    "leak": _IDRNN.leak,
    "tau": BY_ALGORITHM["instantaneous"]["tau"],  # 0.15, as sigma
    "bias": _IDRNN.bias,
    "eta": _IDRNN.eta,
    "regularizer": _IDRNN.regularizer,
    "symmetrize": _IDRNN.symmetrize,
    "readout_init_std": _IDRNN.pr_init_std,
    "u_min": -_IDRNN.u_start,  # the IDRNN's starting range, fixed
    "u_max": _IDRNN.u_start,
    "noise_std": 0.0,
    "noise_ticks": 0,
    "readout_inputs": False,
    "readout_bias": False,
}
"""Default parameters: the paper's heating-tank ``delay``, ``lam``, ``mu``; the rest the IDRNN's."""


class DRA(StatefulController):
    """Double reservoir architecture controller (Waegeman et al. 2012; docs/plants.rst section 4).

    Parameters
    ----------
    delay : int
        ``delta >= 1``: the inverse model spans ``delta`` ticks, and the reference is taken
        ``delta`` ticks ahead (``preview``).
    seed : int, SeedSequence or Generator, optional
        Fixes the shared reservoir weights, the initial read-out and the exploration noise.
    n_y, n_u : int
        Measured outputs (all follow the reference) and actions.
    lam, mu : float
        RLS forgetting factor in ``(0, 1]`` and non-fading regularisation ``>= 0``.
    n_r, sigma, reservoir_scale, input_std, leak, tau, bias : see :class:`Reservoir`
        The shared reservoir; ``input_std`` is the std of both input groups.
    eta : float
        ``P <- eta I`` at start.
    regularizer, symmetrize : see :func:`~ideomotor_ctrl.rls.rls_step`
    readout_init_std : float
        Std of the random initial read-out (the source of exploration).
    u_min, u_max : float or array_like
        Action limits in normalised units; the emitted, and so the learned, action is clipped.
    noise_std : float
        Std of the optional exploration noise added to the action.
    noise_ticks : int
        Number of ticks (from the start) during which the noise is added.
    readout_inputs, readout_bias : bool
        Also feed the read-out the reservoir's inputs and a constant 1 (features
        ``[v, inputs, 1]`` instead of ``v``).
    learn : bool
        False gives the frozen form: read-out fixed, state = control reservoir only.

    Examples
    --------
    >>> c = DRA(seed=1, delay=5)
    >>> c.state.v_c.shape, c.state.W.shape, c.preview
    ((100,), (1, 100), 5)
    """

    def __init__(self, *, seed=None, n_y: int = 1, n_u: int = 1, learn: bool = True, **params):
        unknown = set(params) - set(DEFAULTS)
        if unknown:
            raise TypeError(f"DRA got unknown parameters {sorted(unknown)}: "
                            f"allowed {sorted(DEFAULTS)}")
        p = DEFAULTS | params
        self.seed = seed
        self.learn = check_bool("learn", learn)
        self.delay = check_int("delay", p["delay"], low=1)
        self.preview = self.delay
        self.n_y = check_int("n_y", n_y, low=1)
        self.n_u = check_int("n_u", n_u, low=1)
        self.n_ref = self.n_y
        self.lam = check_real("lam", p["lam"], low=0.0, high=1.0, low_open=True)
        self.mu = check_real("mu", p["mu"], low=0.0)
        self.eta = check_real("eta", p["eta"], low=0.0, low_open=True)
        self.regularizer = check_choice("regularizer", p["regularizer"], rls.REGULARIZERS)
        self.symmetrize = check_bool("symmetrize", p["symmetrize"])
        check_choice("reservoir_scale", p["reservoir_scale"], SCALES)
        self.readout_init_std = check_real("readout_init_std", p["readout_init_std"], low=0.0)
        self.u_min = check_array("u_min", np.broadcast_to(p["u_min"], (self.n_u,)), allow_inf=True)
        self.u_max = check_array("u_max", np.broadcast_to(p["u_max"], (self.n_u,)), allow_inf=True)
        if np.any(self.u_min >= self.u_max):
            raise ValueError(f"u_min={self.u_min} must be below u_max={self.u_max}")
        self.noise_std = check_real("noise_std", p["noise_std"], low=0.0)
        self.noise_ticks = check_int("noise_ticks", p["noise_ticks"], low=0)
        self.params = p | {"delay": self.delay}

        rng = generator(seed)
        std = check_real("input_std", p["input_std"], low=0.0)
        self.reservoir = Reservoir.random(
            check_int("n_r", p["n_r"], low=1), [self.n_y, self.n_y], input_std=[std, std],
            sigma=p["sigma"], scale=p["reservoir_scale"], seed=rng, leak=p["leak"],
            tau=p["tau"], bias=p["bias"])
        self.n_r = self.reservoir.n_r
        self.readout_inputs = check_bool("readout_inputs", p["readout_inputs"])
        self.readout_bias = check_bool("readout_bias", p["readout_bias"])
        self.n_features = (self.n_r + 2 * self.n_y * self.readout_inputs
                           + int(self.readout_bias))
        self._readout0 = rng.normal(0.0, self.readout_init_std, (self.n_u, self.n_features))
        self._noise = rng.normal(0.0, self.noise_std, (self.noise_ticks, self.n_u))
        self._frozen_W = None if self.learn else self._readout0.copy()
        self.state = StateVector(self._layout())
        self._work = rls.RLSWorkspace(self.n_features)
        self._phi = np.ones(self.n_features)
        self._inputs = np.empty(2 * self.n_y)
        self._h = np.empty(self.n_r)
        self._signals: dict[str, np.ndarray] = {}
        self._last: tuple[np.ndarray, np.ndarray | None] | None = None
        self.signal_units = {"inverse_model": "u", "learned_action": "u"}
        self.reset()

    @classmethod
    def for_plant(cls, plant, **params) -> DRA:
        """A DRA sized for ``plant`` whose action limits are the plant's, in the plant's
        normalised units (the defaults, +-10, where the plant has none).

        Warns
        -----
        UserWarning
            When ``plant`` delays its input (``plant.delay`` ticks,
            :class:`~ideomotor_ctrl.plants.InputDelay`) by ``delay`` ticks or more: the
            inverse model then relates ``u[k - delay]`` to a ``y[k]`` it has not reached.
        """
        check_plant("plant", plant)
        lo, hi = normalised_limits(plant)
        params.setdefault("u_min", np.where(np.isfinite(lo), lo, DEFAULTS["u_min"]))
        params.setdefault("u_max", np.where(np.isfinite(hi), hi, DEFAULTS["u_max"]))
        ctrl = cls(n_y=plant.n_y, n_u=plant.n_u, **params)
        warn_if_short_of_dead_time("DRA.for_plant", plant, ctrl.delay, 0)
        return ctrl

    # --- set-up -----------------------------------------------------------------------------
    def _layout(self) -> dict[str, tuple[int, ...]]:
        n, m, d = self.n_r, self.n_features, self.delay
        if not self.learn:
            return {"v_c": (n,)}
        return {"tick": (), "v_t": (n,), "v_c": (n,), "W": (self.n_u, m), "P": (m, m),
                "y_past": (d + 1, self.n_y), "u_past": (d, self.n_u)}

    def reset(self) -> None:
        """Back to the start: reservoirs at rest, the random initial read-out, ``P = eta I``."""
        s = self.state
        s.flat[...] = 0.0
        if self.learn:
            s.W[...] = self._readout0
            np.fill_diagonal(s.P, self.eta)

    @property
    def tick(self) -> int:
        """Ticks run since the last reset (0 for the frozen form, which has no clock)."""
        return int(self.state.get("tick")) if self.learn else 0

    @property
    def W(self) -> np.ndarray:
        """The shared read-out."""
        return self.state.W if self.learn else self._frozen_W

    # --- the algorithm ----------------------------------------------------------------------
    def _check(self, y, r) -> tuple[np.ndarray, np.ndarray]:
        y = check_vector(y, self.n_y, "y", "DRA", "n_y, one per plant output")
        r = check_vector(r, self.n_y, "r", "DRA", "one per plant output")
        if not (all_finite(y) and all_finite(r)):
            raise ControllerFault(f"DRA got a non-finite input y={y}, r={r} at tick {self.tick}")
        return y, r

    def _delayed_y(self, y: np.ndarray, tick: int) -> np.ndarray:
        """``y[k - delta]`` (``y[0]`` before it exists, which is ``y`` at tick 0)."""
        if tick == 0:
            return y
        if tick < self.delay:
            return self.state.y_past[0]
        return self.state.y_past[(tick + 1) % (self.delay + 1)]

    def _inputs_of(self, first: np.ndarray, second: np.ndarray) -> np.ndarray:
        self._inputs[: self.n_y] = first
        self._inputs[self.n_y :] = second
        return self._inputs

    def _features(self, v: np.ndarray, inputs: np.ndarray, out: np.ndarray) -> np.ndarray:
        """The read-out's input: ``v``, then the inputs and a 1 when asked for."""
        n = self.n_r
        out[:n] = v
        if self.readout_inputs:
            out[n : n + inputs.size] = inputs
        return out  # the trailing 1 of the bias, when there is one, is never overwritten

    def _emit(self, u: np.ndarray, tick: int) -> np.ndarray:
        if self.learn and tick < self.noise_ticks:
            u = u + self._noise[tick]
        return np.clip(u, self.u_min, self.u_max)

    def output(self, y, r) -> np.ndarray:
        """The action :meth:`step` would return for ``(y, r)``, without changing the state.

        O(n_r^2): the RLS change of ``W`` reaches the new control state through the gain alone.
        """
        y, r = self._check(y, r)
        s, tick, res = self.state, self.tick, self.reservoir
        inputs = self._inputs_of(y, r)
        phi_c = self._features(res.step(s.v_c, inputs), inputs, np.ones(self.n_features))
        u = self.W @ phi_c
        if self.learn and tick >= self.delay:
            inputs = self._inputs_of(self._delayed_y(y, tick), y)
            phi_t = self._features(res.step(s.v_t, inputs), inputs, self._phi)
            g, denom, *_ = rls.gain(s.P, phi_t, self.mu, self.lam, self.regularizer, self._work)
            err = s.u_past[tick % self.delay] - s.W @ phi_t
            u += err * (float(g @ phi_c) / denom)
        return self._emit(u, tick)

    def step(self, y, r) -> np.ndarray:
        """One tick with measurement ``y[k]`` and reference ``r[k + delta]``; returns ``u[k]``.

        Raises
        ------
        ControllerFault
            When ``y`` or ``r`` is not finite or the RLS step would write non-finite values;
            the read-out and ``P`` are then left as they were.
        """
        y, r = self._check(y, r)
        s, tick, res = self.state, self.tick, self.reservoir
        if self.learn:
            d = self.delay
            inputs = self._inputs_of(self._delayed_y(y, tick), y)
            if tick == 0:
                s.y_past[...] = y
            s.y_past[tick % (d + 1)] = y
            res.advance(s.v_t, res.drive(s.v_t, inputs, out=self._h), out=s.v_t)
            phi = self._features(s.v_t, inputs, self._phi)
            self._last = (s.W @ phi, None)  # the signals, made when asked for
            self._signals = {}
            if tick >= d:
                applied = s.u_past[tick % d]
                try:
                    rls.rls_step(s.P, s.W, applied, phi, mu=self.mu, lam=self.lam,
                                 regularizer=self.regularizer, symmetrize=self.symmetrize,
                                 work=self._work)
                except rls.NumericalFault as exc:
                    raise ControllerFault(f"DRA at tick {tick}: {exc}") from exc
                self._last = (self._last[0], applied.copy())
        inputs = self._inputs_of(y, r)
        res.advance(s.v_c, res.drive(s.v_c, inputs, out=self._h), out=s.v_c)
        u = self._emit(self.W @ self._features(s.v_c, inputs, self._phi), tick)
        if self.learn:
            s.u_past[tick % self.delay] = u
            s.set("tick", tick + 1)
        return u

    # --- inspection, checkpoints, frozen form -----------------------------------------------
    def signals(self) -> dict[str, np.ndarray]:
        """Internal signals of the last tick: ``inverse_model`` (``W v_t`` before the RLS step,
        the estimate of ``u[k - delta]``) and ``learned_action`` (the applied ``u[k - delta]``
        it was trained on; NaN before ``k = delta``)."""
        if self._last is not None and not self._signals:
            inverse_model, learned = self._last
            self._signals = {"inverse_model": inverse_model, "learned_action": (
                np.full(self.n_u, np.nan) if learned is None else learned)}
        return self._signals

    def frozen(self) -> DRA:
        """A learning-off copy with the current read-out and control reservoir (state ``v_c``).

        Examples
        --------
        >>> DRA(seed=0).frozen().state.flat.size
        100
        """
        params = {k: v for k, v in self.params.items() if k in DEFAULTS}
        twin = DRA(seed=self.seed, n_y=self.n_y, n_u=self.n_u, learn=False, **params)
        twin._frozen_W = self.W.copy()
        twin.state.v_c[...] = self.state.v_c
        return twin
