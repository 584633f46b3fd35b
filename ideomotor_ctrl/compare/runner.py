"""One run of a scenario, from its plain description to arrays and metrics.

:func:`run_task` is the only function the executors call: it rebuilds the plant, the controller
and the reference from the task dict (:meth:`~ideomotor_ctrl.compare.scenario.Scenario.tasks`),
runs them through :func:`ideomotor_ctrl.simulate` and computes the metrics with the
:class:`~ideomotor_ctrl.simulate.SimulationResult` methods and :mod:`ideomotor_ctrl.metrics`.
Nothing depends on the process it runs in, so serial, process and Dask runs agree bit for bit.

A controller that must know the plant (a PID tuned by a relay experiment on it, a model-based
controller whose model is the plant, limits taken from the plant) receives it through a
keyword of its registered factory: ``plant`` when the factory declares that parameter
(``plant_arg = "auto"``), or the keyword the scenario names (``plant_arg = "model"``).  What the
controller then reports about itself (its ``params``, ``tuning`` or ``settings()`` mappings) is
recorded in the run's configuration.

The controller is drawn from the stream ``seed_stream`` of the run's seed, the plant from
stream 0 (:func:`~.builders.streams_of`).  A controller built as a
:class:`~.builders.Continuation` starts the loop at its plant state and reference tick.  With
the reference's ``timing = "announced"``, or a continuation, ``simulate`` is handed the
reference as the controller must see it (:func:`~.builders.shown_reference`) and the metrics
are computed against the goal ``r[k]`` of the run's own ticks.  Each run also records whether
its output runs away at the end (``running_away``, :func:`ideomotor_ctrl.metrics.running_away`)
for the reports' diverged rule.

Examples
--------
>>> from ideomotor_ctrl.compare.scenario import loads
>>> task = loads('[scenario]\\nname="t"\\nsteps=40\\nseeds=1\\n[[plants]]\\nname="rnn-converging"'
...              '\\n[[controllers]]\\nname="idrnn"\\n').tasks()[0]
>>> out = run_task(task)
>>> out["meta"]["status"], out["arrays"]["y"].shape
('finished', (40, 1))
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import platform
import sys
import time
from collections.abc import Mapping
from importlib import metadata

import numpy as np

from .. import metrics
from ..seeding import seed_streams
from ..simulate import simulate
from .builders import (
    Continuation,
    build_controller,
    build_plant,
    jsonable,
    make_reference,
    shown_reference,
    streams_of,
)
from .scoring import compute_metrics

VERSIONED = ("ideomotor-ctrl", "numpy", "scipy", "control", "casadi", "matplotlib", "dask",
             "distributed")


def controller_settings(ctrl) -> dict:
    """What a built controller says about its settings: its ``params``, ``tuning`` and
    ``settings()`` mappings where it has them (a tuning procedure's outcome goes there)."""
    out = {}
    for attr in ("params", "tuning", "settings"):
        value = getattr(ctrl, attr, None)
        if callable(value):
            try:
                value = value()
            except TypeError:
                continue
        if isinstance(value, Mapping):
            out[attr] = jsonable(value)
    return out


def versions() -> dict[str, str]:
    """Python, platform, and the versions of the package and its dependencies (read once a
    process: reading the installed metadata took a third of a 60-tick run)."""
    return dict(_versions())


@functools.cache
def _versions() -> dict[str, str]:
    out = {"python": sys.version.split()[0], "platform": platform.platform()}
    for name in VERSIONED:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


def run_task(task: Mapping) -> dict:
    """Run one task; returns ``{"key", "arrays": {name: ndarray}, "meta": {...}}``.

    ``meta`` holds the task itself (configuration and seed), the controller's settings, the
    status, end tick and message of the run, its metrics, the wall time and the versions.
    The run uses one BLAS thread (``threadpoolctl``): the products are small, the executors
    parallelise over runs, and OpenBLAS's own threads made a run 20 times slower on a loaded
    2-core machine (measured: 65 s against 3.1 s for 1000 IDRNN ticks).  The numbers are the
    same either way.
    """
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        return _run_task(task)


def _run_task(task: Mapping) -> dict:
    for mod in task.get("imports", ()):
        importlib.import_module(mod)
    spec, ref, steps = task["controller"], task["reference"], task["steps"]
    ctrl_ss, extra = streams_of(task["seed"], spec)
    t0 = time.perf_counter()
    plant = build_plant(task["plant"], seed_streams(task["seed"])[0])
    ctrl = build_controller(spec, plant, ctrl_ss, reference=ref, extra_seeds=extra)
    x0, start, details = None, 0, {}
    if isinstance(ctrl, Continuation):
        x0, start, details, ctrl = ctrl.x0, ctrl.start_tick, ctrl.details, ctrl.controller
    built = time.perf_counter()
    preview = int(getattr(ctrl, "preview", 0) or 0)
    ahead = ref.get("timing", "ahead") == "ahead"  # shown r[k + preview] (builders.TIMINGS)
    plain = start == 0 and ahead
    shown = make_reference(ref) if plain else shown_reference(ref, steps, start, preview)
    # A run that overflows ends with a status and its message (simulate's faults), which
    # numpy's floating-point warnings, printed by every worker, would only repeat.
    with np.errstate(over="ignore", invalid="ignore"):
        res = simulate(plant, ctrl, shown, steps, x0=x0, record=task.get("record", ()))
    if not plain:  # score against the goal r[k] of the run's own ticks (builders.TIMINGS)
        goal = make_reference(ref)(np.arange(start, start + res.end_tick))
        res = dataclasses.replace(res, r=goal.reshape(res.end_tick, -1)[:, : res.r.shape[1]])
    done = time.perf_counter()
    arrays = {"y": res.y, "u": res.u, "r": res.r}
    arrays |= {f"signal.{k}": np.asarray(v) for k, v in res.signals.items()}
    meta = {
        "key": task["key"],
        "task": dict(task),
        "settings": controller_settings(ctrl) | ({"initialisation": jsonable(details)}
                                                   if details else {}),
        "running_away": bool(res.finished and metrics.running_away(res.tracked, res.r)),
        "start_tick": start,
        "plant_dt": jsonable(plant.dt),
        "status": res.status,
        "end_tick": res.end_tick,
        "message": res.message,
        # a controller shown r[k + preview] answers a reference change that much early
        "metrics": compute_metrics(res, task["metrics"], lookahead=preview if ahead else 0),
        "seconds_build": built - t0,
        "seconds_run": done - built,
        "versions": versions(),
    }
    return {"key": task["key"], "arrays": arrays, "meta": meta}
