"""Procedures that run closed loops: the floor above :mod:`ideomotor_ctrl.simulate`.

What needs a closed loop to make or tune a controller lives here, so that the controllers
themselves never import ``simulate``:

- :mod:`~ideomotor_ctrl.procedures.pid_tuning`: relay autotuning and optimised tuning of the PID,
  and the ``pid-relay`` and ``pid-optimised`` controllers of the registry (a PID tuned by a
  relay experiment on the plant it is made for; one whose gains minimise the error of
  simulated runs on a copy of that plant, started from the relay tuning);
- :mod:`~ideomotor_ctrl.procedures.initialise`: a controller initialised from the recorded run of
  another (the IDRNN from a DRA, as the paper's heating-tank experiment does);
- :mod:`~ideomotor_ctrl.procedures.reward`: the ``without-reward`` controller of the registry (a
  registered controller on a rewarded plant's own outputs: the baselines of reward-driven
  control).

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
from ..validation import check_plant
from .initialise import initialise_from
from .pair_tuning import LoopView, relay_autotune_pair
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
    check_plant("plant", plant)
    return relay_autotune(plant, rule=rule).pid(**params)


def pid_optimised(seed=None, plant=None, reference=None, *, steps: int = 1000,
                  effort: float = 0.01, maxfev: int = 200, **params):
    """The registry's ``pid-optimised``: a PID whose gains minimise IAE plus an effort term over
    ``steps`` ticks of ``reference`` on a copy of ``plant`` (:func:`optimize_tuning`, started
    from the relay tuning).  It is tuned on the plant itself, so it knows more than a relay
    experiment tells: a bound for a PID, as NEPSAC on the plant's equations is for an NMPC.

    Parameters
    ----------
    seed : optional
        Unused (the tuning is deterministic); accepted for the registry.
    plant : Plant
        The plant the tuning runs are simulated on (deep-copied; required).
    reference : Target, callable, scalar or array, optional
        The tuning runs' reference (default: the relay tuning's set point held).
    steps, effort, maxfev
        Of :func:`optimize_tuning`; defaults 1000, 0.01, 200.
    **params
        Overrides of the tuned :class:`~ideomotor_ctrl.controllers.pid.PID`'s parameters.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("first-order-lag")
    >>> pid = pid_optimised(plant=plant, reference=1.0, steps=300, maxfev=20)
    >>> pid.dt, pid.kp > 0
    (0.1, True)
    """
    if plant is None:
        raise ValueError("pid-optimised needs plant=...: it is tuned by runs on a copy of it")
    check_plant("plant", plant)
    start = relay_autotune(plant)
    target = start.record.get("r0", 0.0) if reference is None else reference
    return optimize_tuning(plant, target, steps=steps, effort=effort, maxfev=maxfev,
                           start=start).pid(**params)


def pid_pair(seed=None, plant=None, pairing=(0, 1), rule: str = "ziegler-nichols",
             sequential: bool = True):
    """The registry's ``pid-pair``: a decentralised
    :class:`~ideomotor_ctrl.controllers.pid_pair.PIDPair` tuned on ``plant`` loop by loop by
    :func:`relay_autotune_pair` (``pairing``, ``rule``, ``sequential`` of it).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> pid_pair(plant=ic.plants.make("quadruple-tank-nonmin-phase"), pairing=[1, 0]).pairing
    (1, 0)
    """
    if plant is None:
        raise ValueError("pid-pair needs plant=...: it is tuned by relay experiments on it")
    return relay_autotune_pair(plant, pairing=tuple(pairing), rule=rule, sequential=sequential)


controllers.register("pid-relay", pid_relay,
                     "PID tuned by a relay experiment on the plant (Astrom-Hagglund), "
                     "Ziegler-Nichols rule")
controllers.register("pid-optimised", pid_optimised,
                     "PID whose gains minimise IAE + effort on simulated runs of a copy of the "
                     "plant, from the relay tuning (a bound: it is tuned on the plant itself)")
controllers.register("pid-pair", pid_pair,
                     "two PIDs, u[i] on y[pairing[i]], relay-tuned loop by loop (the second "
                     "with the first closed), Ziegler-Nichols")

from . import reward  # noqa: E402, F401  (registers without-reward)

__all__ = ["LoopView", "TuningResult", "initialise_from", "optimize_tuning", "pid_optimised",
           "pid_pair", "pid_relay", "relay_autotune", "relay_autotune_pair"]
