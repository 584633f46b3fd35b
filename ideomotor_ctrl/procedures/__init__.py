"""Procedures that run closed loops: the floor above :mod:`ideomotor_ctrl.simulate`.

What needs a closed loop to make or tune a controller lives here, so that the controllers
themselves never import ``simulate``:

- :mod:`~ideomotor_ctrl.procedures.pid_tuning`: relay autotuning and optimised tuning of the PID,
  and the ``pid-relay`` controller of the registry (a PID tuned by a relay experiment on the
  plant it is made for);
- :mod:`~ideomotor_ctrl.procedures.initialise`: a controller initialised from the recorded run of
  another (the IDRNN from a DRA, as the paper's heating-tank experiment does).

Importing :mod:`ideomotor_ctrl` imports this package, so its registrations are there for
``ic.controllers.make``.

Examples
--------
>>> import ideomotor_ctrl as ic
>>> ctrl = ic.controllers.make("pid-relay", plant=ic.plants.make("rnn-converging", seed=1))
>>> type(ctrl).__name__, ctrl.dt
('PID', 1.0)
"""

from __future__ import annotations

from .. import controllers
from .initialise import initialise_from
from .pid_tuning import TuningResult, optimize_tuning, relay_autotune


def pid_relay(seed=None, plant=None, rule: str = "ziegler-nichols", **params):
    """The registry's ``pid-relay``: a PID tuned on ``plant`` by :func:`relay_autotune`.

    Parameters
    ----------
    seed : optional
        Unused (the PID is deterministic); accepted for the registry.
    plant : Plant
        The plant the relay experiment runs on (required).
    rule : {"ziegler-nichols", "tyreus-luyben"}
        Tuning rule.
    **params
        Overrides of the tuned :class:`~ideomotor_ctrl.controllers.pid.PID`'s parameters.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> pid_relay(plant=ic.plants.make("heating-tank")).dt
    2.0
    """
    if plant is None:
        raise ValueError("pid-relay needs plant=...: it is tuned by an experiment on the plant")
    return relay_autotune(plant, rule=rule).pid(**params)


controllers.register("pid-relay", pid_relay,
                     "PID tuned by a relay experiment on the plant (Astrom-Hagglund), "
                     "Ziegler-Nichols rule")

__all__ = ["TuningResult", "initialise_from", "optimize_tuning", "pid_relay", "relay_autotune"]
