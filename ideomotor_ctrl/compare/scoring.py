"""The metrics of a finished run under a scenario's metrics settings.

:func:`compute_metrics` is what the runner stores for each run: the base metrics of
:meth:`~ideomotor_ctrl.simulate.SimulationResult.metrics`, the paper's sliding index where a
``window`` is set (and its readings at ``index_at`` ticks), the convergence tick, and the worst
window after ``settle``; the names it computes are
:func:`~ideomotor_ctrl.compare.validate.metric_names`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .. import metrics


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
    return {k: float(v) for k, v in out.items()}
