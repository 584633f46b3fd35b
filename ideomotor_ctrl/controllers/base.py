"""The controller contract: the protocol, the fault, and the base of the package's controllers.

A controller is anything with ``reset()`` and ``step(y, r) -> u``; :func:`simulate` accepts a
user's own class of that shape.  Optional members that the package's controllers provide:

``n_y``, ``n_u``
    Signal counts (measured outputs, actions).
``n_ref`` or ``controlled``
    Reference channels: ``n_ref``, else ``len(controlled)`` (the IDRNN follows the reference on
    its ``controlled`` outputs; its ``n_r`` is the reservoir size), else ``n_y``.
``preview``
    How many ticks ahead the reference must be given (the DRA needs ``r[k + delta]``); ``simulate``
    then passes ``r[k + preview]`` as ``r`` at tick ``k``.  0 when absent.
``signals()``
    Internal signals of the last tick (the IDRNN's prediction, perception, future prediction),
    recorded by ``simulate`` on request.
``state`` (a :class:`~ideomotor_ctrl.state.StateVector`), ``output(y, r)``, ``frozen()``
    Explicit state, the pure action of the coming tick, and a learning-off copy, for the
    python-control adapter and for checkpoints.

The readers of these members (:func:`signal_counts`, :func:`state_floats`,
:func:`normalised_limits`, :func:`declared_dead_time`) live in :mod:`ideomotor_ctrl.protocols`,
the python-control adapter (:func:`controller_iosystem`, :func:`plant_iosystem`,
:func:`time_response`) in :mod:`ideomotor_ctrl.iosys`; both are importable from here too.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..protocols import (
    FORMS,
    Controller,
    declared_dead_time,
    normalised_limits,
    signal_counts,
    state_floats,
)

ADAPTER_NAMES = ("controller_iosystem", "plant_iosystem", "time_response")
"""Names of :mod:`ideomotor_ctrl.iosys` that this module still gives (imported on first use)."""


def __getattr__(name: str):
    """The python-control adapter's names, loaded on first use (``control`` is slow to import)."""
    if name in ADAPTER_NAMES:
        from .. import iosys

        return getattr(iosys, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class ControllerFault(RuntimeError):
    """A controller could not produce a finite action; its learned state was left finite."""


def warn_if_short_of_dead_time(who: str, plant, delay: int, reach: int) -> None:
    """Warn where ``plant`` delays its input (``plant.delay`` ticks,
    :class:`~ideomotor_ctrl.plants.InputDelay`) past the output a controller relates its
    action ``u[k]`` to, ``y[k + delay + reach]`` (the IDRNN: its future read-out's output,
    ``reach = 1``; the DRA: its inverse model's, ``reach = 0``): no action it learns shows there.
    The dead time is the one the plant declares; :func:`~ideomotor_ctrl.controllers.nmpc.dead_time`
    finds any plant's, but in CasADi, which the model-free controllers do not import.

    Examples
    --------
    >>> import warnings, ideomotor_ctrl as ic
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warn_if_short_of_dead_time("IDRNN", ic.plants.make("rnn-delayed"), 20, 1)
    >>> print(caught[0].message)  # doctest: +NORMALIZE_WHITESPACE
    IDRNN: delay=20 on rnn-delayed, whose input is delayed 50 ticks: u[k] first shows in
    y[k + 51], past y[k + 21], the output IDRNN relates it to; pass delay >= 50 (the paper:
    the dead time + 5)
    """
    dead = declared_dead_time(plant)
    if delay + reach <= dead:
        warnings.warn(f"{who}: delay={delay} on {plant.name}, whose input is delayed {dead} "
                      f"ticks: u[k] first shows in y[k + {dead + 1}], past y[k + "
                      f"{delay + reach}], the output {who} relates it to; pass delay >= "
                      f"{dead + 1 - reach} (the paper: the dead time + 5)", UserWarning,
                      stacklevel=3)


class IOSystemMixin:
    """Gives a controller :meth:`to_iosystem`; needs ``n_y``, ``n_u``, ``state``, ``step``."""

    def to_iosystem(self, **kwargs):
        """This controller as a python-control system: :func:`controller_iosystem`."""
        from ..iosys import controller_iosystem

        return controller_iosystem(self, **kwargs)


class StatefulController(IOSystemMixin):
    """Base of the package's controllers: checkpoints of the explicit ``state``
    (a :class:`~ideomotor_ctrl.state.StateVector`) and :meth:`to_iosystem`.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> ctrl = ic.PID(kp=1.0)
    >>> saved = ctrl.get_state()
    >>> ctrl.set_state(saved)
    """

    def get_state(self) -> np.ndarray:
        """A copy of the whole state (a checkpoint)."""
        return self.state.flat.copy()

    def set_state(self, flat) -> None:
        """Resume from :meth:`get_state`'s vector, bit for bit."""
        self.state.copy_from(flat)


__all__ = ["FORMS", "Controller", "ControllerFault", "IOSystemMixin", "StatefulController",
           "declared_dead_time", "normalised_limits", "signal_counts", "state_floats",
           "warn_if_short_of_dead_time"]
