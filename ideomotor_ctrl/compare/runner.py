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

import importlib
import inspect
import math
import platform
import sys
import time
from collections.abc import Mapping
from importlib import metadata

import numpy as np

from .. import controllers, metrics, plants
from ..seeding import seed_streams
from ..simulate import simulate
from .scenario import REFERENCES

VERSIONED = ("ideomotor-ctrl", "numpy", "scipy", "control", "casadi", "matplotlib", "dask",
             "distributed")


def build_plant(spec: Mapping, seed):
    """The plant ``spec["name"]`` of the registry with ``spec["params"]`` and ``seed``."""
    return plants.make(spec["name"], seed=seed, **spec.get("params", {}))


def build_controller(spec: Mapping, plant, seed):
    """The controller of ``spec`` for ``plant``, given the plant if its factory asks for it."""
    params = dict(spec.get("params", {}))
    arg = spec.get("plant_arg", "auto")
    if arg == "auto":
        try:
            sig = inspect.signature(controllers.factory(spec["name"]))
            arg = "plant" if "plant" in sig.parameters else ""
        except (TypeError, ValueError):
            arg = ""
    if arg:
        params[arg] = plant
    return controllers.make(spec["name"], seed=seed, **params)


def make_reference(spec: Mapping):
    """The :class:`~ideomotor_ctrl.targets.Target` of a reference table (``kind`` + params)."""
    params = {k: v for k, v in spec.items() if k != "kind"}
    return REFERENCES[spec["kind"]](**params)


def jsonable(value, depth: int = 0):
    """A JSON-safe copy of ``value`` (arrays to lists, objects to their ``repr``)."""
    if depth > 6:
        return repr(value)
    if isinstance(value, Mapping):
        return {str(k): jsonable(v, depth + 1) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v, depth + 1) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist() if value.size <= 64 else f"array{value.shape}"
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if value is None or isinstance(value, (str, int, float, bool)):
        return value
    return repr(value)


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
    """Python, platform, and the versions of the package and its dependencies."""
    out = {"python": sys.version.split()[0], "platform": platform.platform()}
    for name in VERSIONED:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


def compute_metrics(res, m: Mapping) -> dict[str, float]:
    """The metrics of a run under the metrics settings ``m`` (``inf`` for a failed run)."""
    inf = math.inf
    base = res.metrics(last=m["last"])
    out = {"mae_last": res.mae(last=m["last"], delay=m["delay"]),
           "iae": base["iae"], "ise": base["ise"],
           "u_mean_square": base.get("u_mean_square", inf),
           "u_mean_abs_change": base.get("u_mean_abs_change", inf)}
    if m["window"] > 0:
        idx = res.sliding_l1(window=m["window"], delay=m["delay"]) if res.finished else []
        out["index_final"] = float(idx[-1]) if len(idx) else inf
        out["index_min"] = float(np.min(idx)) if len(idx) else inf
        if m["tolerance"] > 0:
            tick = (metrics.time_to_converge(res.y, res.r, tol=m["tolerance"], window=m["window"],
                                             delay=m["delay"]) if res.finished else None)
            out["converge_tick"] = inf if tick is None else float(tick)
    if m["settle"] > 0:
        out["worst_window"] = res.worst_window(window=m["last"], start=m["settle"],
                                               delay=m["delay"])
    return {k: float(v) for k, v in out.items()}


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
    plant_ss, ctrl_ss = seed_streams(task["seed"])
    t0 = time.perf_counter()
    plant = build_plant(task["plant"], plant_ss)
    ctrl = build_controller(task["controller"], plant, ctrl_ss)
    built = time.perf_counter()
    res = simulate(plant, ctrl, make_reference(task["reference"]), task["steps"],
                   record=task.get("record", ()))
    done = time.perf_counter()
    arrays = {"y": res.y, "u": res.u, "r": res.r}
    arrays |= {f"signal.{k}": np.asarray(v) for k, v in res.signals.items()}
    meta = {
        "key": task["key"],
        "task": dict(task),
        "settings": controller_settings(ctrl),
        "plant_dt": jsonable(plant.dt),
        "status": res.status,
        "end_tick": res.end_tick,
        "message": res.message,
        "metrics": compute_metrics(res, task["metrics"]),
        "seconds_build": built - t0,
        "seconds_run": done - built,
        "versions": versions(),
    }
    return {"key": task["key"], "arrays": arrays, "meta": meta}
