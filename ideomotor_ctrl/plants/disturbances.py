"""Disturbances of ordinary control tasks, as a wrapper of any plant.

:class:`Disturbed` adds to a plant, at the times given in seconds:

- a step load ``load`` at its input from ``load_time`` on (added to the action after the
  action limits, so a load beyond them cannot be cancelled; behind an
  :class:`~ideomotor_ctrl.plants.InputDelay` the delayed sum is limited);
- a step ``output_step`` at its output from ``output_time`` on;
- measurement noise, white and Gaussian, of standard deviation
  ``noise_rms = signal_rms / 10^(snr_db / 20)`` (a signal-to-noise ratio ``snr_db`` in dB of a
  signal of RMS ``signal_rms``, in output units), drawn from the plant's seed;
- a slow drift of the plant's gain: the action is multiplied by ``1 + gain_drift t``
  (``gain_drift`` in 1/s) before the plant sees it.

The wrapper reads the time, so it is ``time_varying``: ``simulate`` gives it ``t = k dt``.  The
registered textbook plants (:mod:`ideomotor_ctrl.plants`) take these as keywords, so a scenario
names them in ``[[plants]] params``.

Examples
--------
>>> from ideomotor_ctrl.plants.textbook import FirstOrderLag
>>> p = Disturbed(FirstOrderLag(), output_step=0.5, output_time=1.0)
>>> float(p.output(p.x0, t=0.0)[0]), float(p.output(p.x0, t=1.0)[0])
(0.0, 0.5)
"""

from __future__ import annotations

import math

import numpy as np

from ..validation import check_real
from .base import Plant

_BLOCK = 4096  # noise is drawn in blocks of ticks, each from its own stream of the seed


class Disturbed(Plant):
    """A plant with an input load step, an output step, measurement noise and a gain drift.

    Parameters
    ----------
    plant : Plant
        The plant disturbed (its ``dt`` must be a number of seconds).
    load, load_time : float
        Step added to the action from ``load_time`` s on (action units); default 0 (none).
    output_step, output_time : float
        Step added to the output from ``output_time`` s on (output units); default 0.
    snr_db : float, optional
        Signal-to-noise ratio of the measurement in dB; default ``None`` (no noise).
    signal_rms : float
        RMS of the signal the ratio refers to, output units, ``> 0``; default 1.
    gain_drift : float
        Relative change of the plant's gain per second; default 0.
    seed : int or numpy.random.SeedSequence, optional
        The noise's seed (the plant's seed; 0 when ``None``).
    name : str, optional
        Default the wrapped plant's name.

    Examples
    --------
    >>> from ideomotor_ctrl.plants.textbook import FirstOrderLag
    >>> Disturbed(FirstOrderLag(), snr_db=20.0).noise_rms
    0.1
    """

    time_varying = True

    def __init__(self, plant: Plant, *, load: float = 0.0, load_time: float = 0.0,
                 output_step: float = 0.0, output_time: float = 0.0,
                 snr_db: float | None = None, signal_rms: float = 1.0,
                 gain_drift: float = 0.0, seed=None, name: str | None = None):
        if plant.dt is True:
            raise ValueError(f"plant {plant.name!r} has no sampling time in seconds: "
                             "a disturbance's times need one")
        self.inner = plant
        self.load = check_real("load", load)
        self.load_time = check_real("load_time", load_time, low=0.0)
        self.output_step = check_real("output_step", output_step)
        self.output_time = check_real("output_time", output_time, low=0.0)
        self.signal_rms = check_real("signal_rms", signal_rms, low=0.0, low_open=True)
        self.snr_db = None if snr_db is None else check_real("snr_db", snr_db)
        self.noise_rms = (0.0 if self.snr_db is None
                          else round(self.signal_rms / 10.0 ** (self.snr_db / 20.0), 12))
        self.gain_drift = check_real("gain_drift", gain_drift)
        if seed is None:
            seed = 0
        self._seed = (seed if isinstance(seed, np.random.SeedSequence)
                      else np.random.SeedSequence(seed))
        self._noise: dict[int, np.ndarray] = {}
        self.delay = getattr(plant, "delay", 0)
        self._setup(name=name or plant.name, x0=plant.x0.copy(), n_u=plant.n_u, n_y=plant.n_y,
                    dt=plant.dt, u_min=plant.u_min, u_max=plant.u_max, scaling=plant.scaling,
                    state_names=plant.state_names, input_names=plant.input_names,
                    output_names=plant.output_names, input_labels=plant.input_labels,
                    output_labels=plant.output_labels)

    def noise(self, tick: int) -> np.ndarray:
        """The measurement noise at ``tick`` (zeros without noise), output units."""
        if self.noise_rms == 0.0:
            return np.zeros(self.n_y)
        block, i = divmod(int(tick), _BLOCK)
        if block not in self._noise:
            ss = np.random.SeedSequence(self._seed.entropy,
                                        spawn_key=(*self._seed.spawn_key, 7919, block))
            self._noise[block] = np.random.default_rng(ss).standard_normal((_BLOCK, self.n_y))
        return self.noise_rms * self._noise[block][i]

    def _dynamics(self, x, u, ops, t: float = 0.0):
        applied = u * (1.0 + self.gain_drift * t)
        if self.load and t >= self.load_time:
            applied = applied + self.load
        if self.inner.time_varying:  # the limits were applied by update: not again
            return self.inner._dynamics(x, applied, ops, t=t)
        return self.inner._dynamics(x, applied, ops)

    def _measure(self, x, ops, t: float = 0.0):
        y = self.inner.output(x, ops, t=t)
        if self.output_step and t >= self.output_time:
            y = y + self.output_step
        if self.noise_rms:
            y = y + self.noise(math.floor(t / float(self.dt) + 0.5))
        return y


__all__ = ["Disturbed"]
