"""What identifies a run: its resolved parameters, the package version and a numerics version.

A run's configuration hash (:func:`config_hash`) is made from the parts of its task that fix
its numbers: the plant (name and parameters), the controller (name and *resolved* parameters,
:meth:`ideomotor_ctrl.registry.Registry.resolve`), the reference, the ticks, the seed and the
seed rule, the metrics settings, the recorded signals, ``ideomotor_ctrl.__version__``,
:data:`NUMERICS_VERSION` and the controller's own entry of :data:`CONTROLLER_NUMERICS`.
Never the bytes of the source: a docstring or comment edit leaves every stored run fresh.
Labels and the spelling of the parameters (a default given or left out) do not count either.

Examples
--------
>>> task = {"key": "p--c--seed0000", "scenario": "s", "seed": 0,
...         "plant": {"name": "p", "label": "p", "params": {}},
...         "controller": {"name": "c", "label": "c", "params": {}, "resolved": {"n": 1}}}
>>> a = config_hash(task)
>>> task["controller"]["label"] = "renamed"
>>> config_hash(task) == a
True
>>> task["controller"]["resolved"] = {"n": 2}
>>> config_hash(task) == a
False
"""

from __future__ import annotations

import hashlib
import json

from .._version import __version__

#: Bump this integer in the commit that changes results on purpose (a new default, a fixed
#: bug in a controller or a metric): every stored run and every committed report becomes
#: stale (``ideomotor-ctrl compare --check``).  Refactors that keep the numbers leave it alone.
NUMERICS_VERSION = 1

#: The numerics version of one controller, by registry name: bump it in the commit that
#: changes that controller's results on purpose (a fixed bug in it), so that only its runs
#: become stale and the others' keys stay as they were (a name absent here is at 0, which adds
#: nothing to the hash).
#: ``idrnn``, ``idrnn-from-dra`` 1: the integral action sums ``r[k] - y[k]`` where the
#: reference is shown ahead (it compared ``y[k]`` with ``r[k + preview]``).
CONTROLLER_NUMERICS = {"idrnn": 1, "idrnn-from-dra": 1}

#: Task entries that name a run but do not change its numbers.
NOT_HASHED = ("key", "config_hash", "scenario", "imports")


def hashed_body(task: dict) -> dict:
    """The part of ``task`` that fixes the run's numbers (module docstring)."""
    body = {k: v for k, v in task.items() if k not in NOT_HASHED}
    plant = dict(body.get("plant", {}))
    plant.pop("label", None)
    ctrl = dict(body.get("controller", {}))
    ctrl.pop("label", None)
    if "resolved" in ctrl:
        ctrl.pop("params", None)
    body["plant"], body["controller"] = plant, ctrl
    body["version"] = __version__
    body["numerics"] = NUMERICS_VERSION
    own = CONTROLLER_NUMERICS.get(ctrl.get("name"), 0)
    if own:
        body["controller_numerics"] = own
    return body


def config_hash(task: dict) -> str:
    """The configuration hash of ``task``: 20 hex digits of SHA-256 of :func:`hashed_body`."""
    text = json.dumps(hashed_body(task), sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


__all__ = ["CONTROLLER_NUMERICS", "NOT_HASHED", "NUMERICS_VERSION", "config_hash",
           "hashed_body"]
