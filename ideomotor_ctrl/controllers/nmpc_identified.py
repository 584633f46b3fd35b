"""NEPSAC on an identified model: the practitioner's NMPC, which knows the plant only from data.

For its first ``ticks`` ticks (default 500, the IDRNN's warm-up) the controller applies an
identification signal (:func:`~ideomotor_ctrl.identification.excitation`: the IDRNN's AR(1)
babbling by default, or a PRBS) and records the plant's answer; at tick ``ticks`` it fits an
ARX model (linear by default, a polynomial NARX model with ``degrees``) whose orders, dead time
and degree are chosen by validation on the last 30 % of the experiment
(:func:`~ideomotor_ctrl.identification.identify`), and from then on it is
:class:`~ideomotor_ctrl.controllers.nmpc.NEPSAC` with that model (started at the state the
recorded data give).  The experiment's ticks are part of the run: the controller does not
track during them.

What it is told of the plant: its action limits, its scaling (the units the controller's
signals are normalised by) and its sample time, never its equations.  The fit error (the
held-out free-run RMS error over the std of the held-out output) is in :meth:`settings`.
"""

from __future__ import annotations

import numpy as np

from ..identification import EXCITATIONS, identify
from ..identification import excitation as excitation_signal
from ..seeding import generator
from ..validation import check_choice, check_int, check_vector
from .base import ControllerFault
from .nmpc import NEPSAC


class IdentifiedNEPSAC:
    """NEPSAC whose model is identified from the plant's answer to an experiment of ``ticks``
    ticks at the start of the run (module docstring).

    Parameters
    ----------
    plant : Plant
        Read for its action limits, scaling, sample time and sizes only (one input, one
        output).
    ticks : int
        Length of the experiment, ``>= 50``; default 500.
    excitation : {"babble", "prbs"}
        The identification signal (normalised units); default ``"babble"``.
    amplitude, coefficient, hold
        Of the signal (:func:`~ideomotor_ctrl.identification.excitation`); defaults 1, 0.9, 5.
    na, nb : sequence of int
        Candidate orders; default ``(1, 2, 3)`` each.
    degrees : sequence of int
        Candidate degrees of the polynomial model; default ``(1,)``, a linear ARX model.  A
        degree above 1 fits the experiment better but extrapolates without bound outside the
        range the experiment visited, where a tracking task soon goes.
    max_delay : int
        Largest dead time tried, ``>= 1``; default 30.
    seed : optional
        Seed of the identification signal.
    **nepsac
        NEPSAC's keywords (``N2``, ``Nu``, ``lam``, ``look_ahead``, ``preview``, ...); with
        ``look_ahead`` give ``preview`` or ``N2`` (the dead time is not known before the fit).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("rnn-converging", seed=1)
    >>> ctrl = IdentifiedNEPSAC(plant, ticks=200, seed=0, N2=20)
    >>> run = ic.simulate(plant, ctrl, 0.5, steps=300)
    >>> abs(float(run.y[-1, 0]) - 0.5) < 1e-3, ctrl.settings()["fit_error"] < 0.05
    (True, True)
    """

    def __init__(self, plant, *, ticks: int = 500, excitation: str = "babble",
                 amplitude: float = 1.0, coefficient: float = 0.9, hold: int = 5,
                 na=(1, 2, 3), nb=(1, 2, 3), degrees=(1,), max_delay: int = 30,
                 seed=None, **nepsac):
        if getattr(plant, "n_u", None) != 1 or getattr(plant, "n_y", None) != 1:
            raise ValueError(f"plant={plant!r}: IdentifiedNEPSAC identifies one-input, "
                             f"one-output plants only")
        self.ticks = check_int("ticks", ticks, low=50)
        self.excitation = check_choice("excitation", excitation, EXCITATIONS)
        self.signal_params = {"amplitude": amplitude, "coefficient": coefficient, "hold": hold}
        self.orders = {"na": tuple(int(v) for v in na), "nb": tuple(int(v) for v in nb),
                       "degrees": tuple(int(v) for v in degrees),
                       "max_delay": check_int("max_delay", max_delay, low=1)}
        self.scaling, self.dt = plant.scaling, plant.dt
        self.u_min, self.u_max = float(plant.u_min[0]), float(plant.u_max[0])
        self.plant_name = plant.name
        self.n_y = self.n_u = 1
        if nepsac.get("look_ahead") and nepsac.get("preview") is None:
            if nepsac.get("N2") is None:
                raise ValueError("IdentifiedNEPSAC with look_ahead=True needs preview=... or "
                                 "N2=...: the dead time is known only after the experiment")
            nepsac["preview"] = nepsac["N2"]
        self.nepsac_params = dict(nepsac)
        self.preview = int(nepsac.get("preview") or 0)
        self.seed = seed
        self._signal = excitation_signal(self.excitation, self.ticks, generator(seed),
                                         **self.signal_params)
        self.reset()

    def reset(self) -> None:
        """Back to the start of the experiment (the recorded data and the model dropped)."""
        self._tick = 0
        self._u = np.empty(self.ticks)
        self._y = np.empty(self.ticks + 1)
        self.controller: NEPSAC | None = None
        self.fit = None
        self._signals: dict[str, np.ndarray] = {}

    def _identify(self) -> None:
        try:
            self.fit = identify(self._u, self._y, **self.orders,
                                u_min=self.u_min, u_max=self.u_max, scaling=self.scaling,
                                dt=self.dt, name=f"narx of {self.plant_name}")
        except (ValueError, np.linalg.LinAlgError) as exc:
            raise ControllerFault(f"IdentifiedNEPSAC: the identification failed: {exc}") from exc
        model = self.fit.model
        self.controller = NEPSAC(model, x0=model.state_from(self._y, self._u),
                                 u0=self._u[-1], **self.nepsac_params)

    def step(self, y, r) -> np.ndarray:
        """One tick: the experiment's action, or (from tick ``ticks`` on) NEPSAC's."""
        y = check_vector(y, 1, "y", "IdentifiedNEPSAC", "single-loop")
        if not np.isfinite(y).all():
            raise ControllerFault(f"IdentifiedNEPSAC got a non-finite measurement y={y}")
        k = self._tick
        self._tick += 1
        if k < self.ticks:
            self._y[k] = self.scaling.physical_y(y)[0]
            u = float(np.clip(self.scaling.physical_u(self._signal[k : k + 1])[0], self.u_min,
                              self.u_max))
            self._u[k] = u
            self._signals = {"identifying": np.array([1.0])}
            return self.scaling.normalise_u(np.array([u]))
        if self.controller is None:
            self._y[k] = self.scaling.physical_y(y)[0]
            self._identify()
        u = self.controller.step(y, r)
        self._signals = dict(self.controller.signals()) | {"identifying": np.array([0.0])}
        return u

    def signals(self) -> dict[str, np.ndarray]:
        """Last tick: ``identifying`` (1 during the experiment) and NEPSAC's signals after it."""
        return self._signals

    @property
    def params(self) -> dict:
        """The experiment's and NEPSAC's parameters as given."""
        return {"ticks": self.ticks, "excitation": self.excitation, **self.signal_params,
                **{k: list(v) if isinstance(v, tuple) else v for k, v in self.orders.items()},
                **self.nepsac_params}

    def settings(self) -> dict:
        """The identification's outcome: ``fit_error``, the chosen ``orders`` ``(na, nb, nk,
        degree)`` and NEPSAC's report (empty before the fit)."""
        if self.fit is None:
            return {}
        out = {"fit_error": self.fit.fit_error, "orders": list(self.fit.model.orders),
               "nepsac": self.controller.params | self.controller.report()}
        if self.fit.model.orders[3] == 1:
            out["arx"] = self.fit.model.coefficients()
        return out

    def __repr__(self) -> str:
        return f"IdentifiedNEPSAC(plant={self.plant_name!r}, ticks={self.ticks})"


__all__ = ["IdentifiedNEPSAC"]
