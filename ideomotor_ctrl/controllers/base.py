"""The controller contract, and the one python-control adapter.

A controller is anything with ``reset()`` and ``step(y, r) -> u``; :func:`simulate` accepts a
user's own class of that shape.  Optional members that the package's controllers provide:

``n_y``, ``n_r``, ``n_u``
    Signal counts (measured outputs, reference channels, actions).
``preview``
    How many ticks ahead the reference must be given (the DRA needs ``r[k + delta]``); ``simulate``
    then passes ``r[k + preview]`` as ``r`` at tick ``k``.  0 when absent.
``signals()``
    Internal signals of the last tick (the IDRNN's prediction, perception, future prediction),
    recorded by ``simulate`` on request.
``state`` (a :class:`~ideomotor_ctrl.state.StateVector`), ``output(y, r)``, ``frozen()``
    Explicit state, the pure action of the coming tick, and a learning-off copy, for the
    python-control adapter and for checkpoints.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Controller(Protocol):
    """What ``simulate`` needs of a controller."""

    def reset(self) -> None:
        """Return to the initial state (same seed, same run)."""

    def step(self, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        """Read ``y[k]`` and ``r[k]`` (or ``r[k + preview]``), learn, and return ``u[k]``."""


class ControllerFault(RuntimeError):
    """A controller could not produce a finite action; its learned state was left finite."""


def plant_iosystem(plant, name=None, **kwargs):
    """A plant as a python-control ``NonlinearIOSystem`` (filled in by the python-control issue)."""
    import control

    return control.nlsys(
        lambda t, x, u, params: plant.update(x, u),
        lambda t, x, u, params: plant.output(x),
        inputs=plant.input_names,
        outputs=plant.output_names,
        states=plant.state_names,
        dt=plant.dt,
        name=name or plant.name,
        **kwargs,
    )
