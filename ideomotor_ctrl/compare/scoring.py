"""The metrics of a finished run under a scenario's metrics settings.

:func:`compute_metrics` is what the runner stores for each run: the base metrics of
:meth:`~ideomotor_ctrl.simulate.SimulationResult.metrics`, the paper's sliding index where a
``window`` is set (and its readings at ``index_at`` ticks), the convergence tick, and the worst
window after ``settle``, and, where a scenario asks (:data:`~.validate.TASK_METRICS`), the
metrics of ordinary control tasks (:func:`task_metrics`); the names it computes are
:func:`~ideomotor_ctrl.compare.validate.metric_names`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .. import metrics


def compute_metrics(res, m: Mapping, *, lookahead: int = 0) -> dict[str, float]:
    """The metrics of a run under the metrics settings ``m`` (``inf`` for a failed run), of a
    controller shown the reference ``lookahead`` ticks ahead (:func:`task_metrics`)."""
    inf = math.inf
    base = res.metrics(last=m["last"])
    # the scenario's default window covers the whole of a shorter run (a given one is checked)
    last = max(min(m["last"], len(res.r) - m["delay"]), 1)
    out = {"mae_last": res.mae(last=last, delay=m["delay"]),
           "iae": base["iae"], "ise": base["ise"],
           "u_mean_square": base.get("u_mean_square", inf),
           "u_mean_abs_change": base.get("u_mean_abs_change", inf)}
    if m["window"] > 0:
        idx = res.sliding_l1(window=m["window"], delay=m["delay"]) if res.finished else []
        out["index_final"] = float(idx[-1]) if len(idx) else inf
        out["index_min"] = float(np.min(idx)) if len(idx) else inf
        if m.get("index_at"):
            every = res.sliding_l1(window=m["window"], delay=m["delay"])
            for t in m["index_at"]:
                i = t - m["delay"] - m["window"]  # the last window known at tick t
                out[f"index_at_{t}"] = float(every[i]) if 0 <= i < len(every) else inf
        if m["tolerance"] > 0:
            tick = (metrics.time_to_converge(res.y, res.r, tol=m["tolerance"], window=m["window"],
                                             delay=m["delay"]) if res.finished else None)
            out["converge_tick"] = inf if tick is None else float(tick)
    if m["settle"] > 0:
        out["worst_window"] = res.worst_window(window=m["last"], start=m["settle"],
                                               delay=m["delay"])
    out |= task_metrics(res, m, lookahead=lookahead)
    return {k: float(v) for k, v in out.items()}


def task_metrics(res, m: Mapping, *, lookahead: int = 0) -> dict[str, float]:
    """The metrics of an ordinary control task that the settings ``m`` ask for (none unless
    ``control``, ``learn_threshold``, ``recovery_at`` or ``u_limits`` is set), times in s.

    ``iae_after`` (from tick ``learn_after``), ``overshoot`` and ``settling_time`` (of the
    set-point steps from ``learn_after`` on, band ``settling_band``; unless ``step_response``
    is false, for a reference that is not piecewise constant), ``total_variation`` of
    the action and ``failed`` (1 for a run that did not finish or whose error over the last
    ``last`` ticks is above the reference's amplitude) with ``control``; ``learn_time`` with
    ``learn_threshold`` (window ``learn_window``, default ``last``); ``recovery_time`` (the
    longest over the ticks ``recovery_at``, threshold ``recovery_threshold``, read up to
    ``lookahead`` ticks before the reference's next change);
    ``limit_share`` with ``u_limits``; with ``band = [low, high]`` (of the first output),
    ``band_share`` and ``band_distance`` from tick ``learn_after`` on and ``band_time`` (s, the
    first tick inside).  A run that did not finish gives ``inf`` (``failed``: 1, ``band_share``:
    0).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> res = SimpleNamespace(y=np.zeros((4, 1)), r=np.ones((4, 1)), u=np.ones((4, 1)), dt=0.1,
    ...                       status="finished", finished=True)
    >>> task_metrics(res, {"last": 2, "u_limits": [-1.0, 1.0]})
    {'limit_share': 1.0}
    """
    dt = 1.0 if res.dt is True else float(res.dt)
    ok = res.finished
    inf = math.inf
    y, r = res.y[:, : res.r.shape[1]], res.r
    out: dict[str, float] = {}
    if m.get("control"):
        start = m.get("learn_after", 0)
        out["iae_after"] = metrics.iae_after(y, r, start=start, dt=dt) if ok else inf
        if m.get("step_response", True):
            out["overshoot"] = metrics.overshoot(y, r, start=start) if ok else inf
            out["settling_time"] = (metrics.settling_time(y, r, start=start, dt=dt,
                                                          band=m.get("settling_band", 0.02))
                                    if ok else inf)
        out["total_variation"] = metrics.total_variation(res.u) if ok else inf
        out["failed"] = float(metrics.failed(y, r, status=res.status,
                                             last=max(min(m["last"], len(r)), 1))
                              if ok else True)
    if m.get("learn_threshold", 0) > 0:
        out["learn_time"] = (metrics.time_to_learn(y, r, threshold=m["learn_threshold"],
                                                   window=m.get("learn_window", m["last"]),
                                                   dt=dt) if ok else inf)
    if m.get("recovery_at"):
        out["recovery_time"] = (max(metrics.recovery_time(y, r, at=t,
                                                          threshold=m["recovery_threshold"],
                                                          dt=dt, lookahead=lookahead)
                                    for t in m["recovery_at"])
                                if ok else inf)
    if m.get("u_limits"):
        lo, hi = m["u_limits"]
        out["limit_share"] = metrics.limit_share(res.u, lo, hi) if ok else inf
    if m.get("band"):
        lo, hi = m["band"]
        start = m.get("learn_after", 0)
        out["band_share"] = metrics.band_share(res.y, lo, hi, start=start) if ok else 0.0
        out["band_distance"] = metrics.band_distance(res.y, lo, hi, start=start) if ok else inf
        out["band_time"] = metrics.time_to_band(res.y, lo, hi, dt=dt) if ok else inf
    return out
