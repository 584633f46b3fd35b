"""Checks of a scenario file's values: every failure a :class:`ScenarioError` naming the file,
the key and what is allowed; the metrics and report options and their defaults.

Examples
--------
>>> metric_names(METRICS_DEFAULT | {"window": 900, "index_at": [5000]})[-3:]
['index_final', 'index_min', 'index_at_5000']
>>> Validator("x").report({"columns": ["median", "p90"]})["diverged"]
'ended-early'
"""

from __future__ import annotations

import inspect
import re

from .. import targets
from .builders import REFERENCE_OPTIONS, REFERENCES, TIMINGS

# The references of ordinary control tasks (targets.TASK_REFERENCES), until the builders'
# REFERENCES table lists them itself: the runner and this check read the one table.
for _kind, _fn in targets.TASK_REFERENCES.items():
    REFERENCES.setdefault(_kind, _fn)

METRICS_DEFAULT = {"last": 100, "delay": 0, "window": 0, "tolerance": 0.0, "settle": 0,
                   "burst_factor": 10.0, "burst_threshold": 0.0, "primary": "mae_last",
                   "success": [0.01, 0.05], "index_at": []}
#: Optional settings of the metrics of ordinary control tasks
#: (:func:`~ideomotor_ctrl.compare.scoring.task_metrics`) and their defaults.  Only the keys a
#: scenario gives enter its settings, so the runs of a scenario without them keep their keys.
TASK_METRICS = {"control": False, "step_response": True, "learn_after": 0,
                "settling_band": 0.02, "learn_threshold": 0.0, "learn_window": 0, "recovery_at": [],
                "recovery_threshold": 0.0, "u_limits": [], "band": []}
BASE_METRICS = ("mae_last", "iae", "ise", "u_mean_square", "u_mean_abs_change")
#: Columns of a report's summary tables (``[report].columns``); ``median:<metric>`` adds the
#: median of another metric with its range over the seeds, ``setting:<name>`` the median of a
#: number the controller reports in its settings (an identified model's ``fit_error``, say).
COLUMNS = {
    "runs": "number of runs",
    "median": "median of the primary metric",
    "quartiles": "first and third quartiles",
    "p90": "90th percentile (the higher of the two values around it)",
    "success": "fraction of runs below each success threshold",
    "failed": "fraction of runs that diverged (under the diverged rule)",
    "diverged": "the same, headed 'diverged'",
    "burst": "runs ending below the first threshold with a burst before (settle > 0)",
    "paper": "the paper's value or note for the plant",
}
#: What the diverged column counts: ``ended-early`` (the runs that did not finish, their
#: metrics infinite) or ``running-away`` (also the finished runs whose output runs away at the
#: end, :func:`ideomotor_ctrl.metrics.running_away`; their metrics stay the ones measured).
DIVERGED_RULES = ("ended-early", "running-away")
#: ``subject``: the controller the standings sentences are about (default: the first);
#: ``against``: labels of controllers whose median those sentences also compare it with
#: (beside the winner).
REPORT_DEFAULT = {"columns": ["runs", "median", "quartiles", "success", "failed", "burst"],
                  "diverged": "ended-early", "subject": "", "against": []}
_LABEL = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


class ScenarioError(ValueError):
    """A scenario that cannot be run: the message names the file, the key and the reason."""


def metric_names(metrics: dict) -> list[str]:
    """Names of the metrics a run computes under the metrics settings ``metrics``."""
    names = list(BASE_METRICS)
    if metrics.get("window", 0) > 0:
        names += ["index_final", "index_min"]
        if metrics.get("tolerance", 0) > 0:
            names.append("converge_tick")
        names += [f"index_at_{t}" for t in metrics.get("index_at", [])]
    if metrics.get("settle", 0) > 0:
        names.append("worst_window")
    if metrics.get("control"):
        names.append("iae_after")
        if metrics.get("step_response", True):
            names += ["overshoot", "settling_time"]
        names += ["total_variation", "failed"]
    if metrics.get("learn_threshold", 0) > 0:
        names.append("learn_time")
    if metrics.get("recovery_at"):
        names.append("recovery_time")
    if metrics.get("u_limits"):
        names.append("limit_share")
    if metrics.get("band"):
        names += ["band_share", "band_distance", "band_time"]
    return names


class Validator:
    """Typed look-ups that raise :class:`ScenarioError` naming the file and the key.

    Examples
    --------
    >>> Validator("f").integer({"steps": 0}, "steps", "[s]", 1, low=1)
    Traceback (most recent call last):
    ...
    ideomotor_ctrl.compare.validate.ScenarioError: f: [s].steps: 0 must be an integer >= 1
    """

    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, reason: str):
        raise ScenarioError(f"{self.source}: {key}: {reason}")

    def keys(self, table: dict, allowed: set[str], where: str) -> None:
        unknown = sorted(set(table) - allowed)
        if unknown:
            self.fail(f"{where}.{unknown[0]}" if where != "top level" else unknown[0],
                      f"unknown key: allowed {sorted(allowed)}")

    def table(self, table: dict, key: str, where: str, required: bool = False) -> dict:
        if key not in table:
            if required:
                self.fail(f"[{key}]", "missing table")
            return {}
        value = table[key]
        if not isinstance(value, dict):
            self.fail(f"{where}.{key}", f"must be a table, got {type(value).__name__}")
        return dict(value)

    def array_of_tables(self, doc: dict, key: str) -> list[dict]:
        value = doc.get(key)
        if not value:
            self.fail(f"[[{key}]]", "at least one entry is needed")
        if not isinstance(value, list) or not all(isinstance(e, dict) for e in value):
            self.fail(f"[[{key}]]", "must be an array of tables ([[...]] entries)")
        return value

    def typed(self, table: dict, key: str, types, where: str, default):
        if key not in table:
            return default
        value = table[key]
        if not isinstance(value, types) or isinstance(value, bool) and types is not bool:
            name = getattr(types, "__name__", str(types))
            self.fail(f"{where}.{key}", f"{value!r} must be of type {name}")
        return value

    def integer(self, table: dict, key: str, where: str, default: int, low: int) -> int:
        value = table.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            self.fail(f"{where}.{key}", f"{value!r} must be an integer >= {low}")
        return value

    def label(self, table: dict, key: str, where: str, default=None, required=False) -> str:
        if key not in table and required:
            self.fail(f"{where}.{key}", "missing")
        value = table.get(key, default)
        if not isinstance(value, str) or not _LABEL.match(value):
            self.fail(f"{where}.{key}", f"{value!r} must be a string of letters, digits, "
                                        "'.', '_' and '-' (used in file names)")
        return value

    def str_list(self, table: dict, key: str, where: str, default: list) -> list[str]:
        value = table.get(key, default)
        if not isinstance(value, list) or not all(isinstance(s, str) for s in value):
            self.fail(f"{where}.{key}", f"{value!r} must be a list of strings")
        return value

    def unique(self, labels: list[str], where: str) -> None:
        seen = set()
        for lab in labels:
            if lab in seen:
                self.fail(where, f"label {lab!r} is used twice: give each entry its own `label`")
            seen.add(lab)

    def registry_name(self, table, key, where, known, kind, check) -> str:
        if key not in table:
            self.fail(f"{where}.{key}", f"missing: name a {kind} of the registry")
        value = table[key]
        if not isinstance(value, str):
            self.fail(f"{where}.{key}", f"{value!r} must be a string")
        if check and value not in known:
            self.fail(f"{where}.{key}", f"unknown {kind} {value!r}: choose one of {sorted(known)}")
        return value

    def reference(self, value, where: str) -> dict:
        if not isinstance(value, dict) or "kind" not in value:
            self.fail(where, f"{value!r} must be a table with a `kind`: one of "
                             f"{sorted(REFERENCES)}")
        kind = value["kind"]
        if kind not in REFERENCES:
            self.fail(f"{where}.kind", f"{kind!r} is unknown: choose one of {sorted(REFERENCES)}")
        timing = value.get("timing", "ahead")
        if timing not in TIMINGS:
            self.fail(f"{where}.timing", f"{timing!r} is unknown: choose one of {list(TIMINGS)}")
        params = {k: v for k, v in value.items() if k not in REFERENCE_OPTIONS}
        fn = REFERENCES[kind]
        allowed = list(inspect.signature(fn).parameters)
        bad = sorted(set(params) - set(allowed))
        if bad:
            self.fail(f"{where}.{bad[0]}", f"unknown for kind {kind!r}: allowed {allowed}")
        needed = [n for n, q in inspect.signature(fn).parameters.items()
                  if q.default is inspect.Parameter.empty and n not in params]
        if needed:
            self.fail(where, f"kind {kind!r} needs {needed} (its keys: {allowed})")
        try:
            fn(**params)
        except (TypeError, ValueError) as exc:
            self.fail(where, str(exc))
        return dict(value)

    def metrics(self, table: dict, where: str, base: dict) -> dict:
        self.keys(table, set(METRICS_DEFAULT) | set(TASK_METRICS), where)
        m = dict(base) | table
        self.task_metrics(m, where)
        for key in ("last", "delay", "window", "settle"):
            self.integer(m, key, where, 0, low=1 if key == "last" else 0)
        for key, low in (("tolerance", 0.0), ("burst_factor", 1.0), ("burst_threshold", 0.0)):
            x = m[key]
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not x >= low:
                self.fail(f"{where}.{key}", f"{x!r} must be a number >= {low:g}")
            m[key] = float(x)
        if m["primary"] not in metric_names(m):
            self.fail(f"{where}.primary", f"{m['primary']!r} is not computed: choose one of "
                                          f"{metric_names(m)}")
        succ = m["success"]
        if (not isinstance(succ, list) or not all(isinstance(s, (int, float))
                                                   and not isinstance(s, bool) and s > 0
                                                   for s in succ)):
            self.fail(f"{where}.success", f"{succ!r} must be a list of positive thresholds")
        m["success"] = [float(s) for s in succ]
        at = m["index_at"]
        if (not isinstance(at, list) or not all(isinstance(t, int) and not isinstance(t, bool)
                                                 and t >= 1 for t in at)):
            self.fail(f"{where}.index_at", f"{at!r} must be a list of ticks >= 1")
        if at and m["window"] <= 0:
            self.fail(f"{where}.index_at", f"{at} needs the sliding index: set window > 0")
        m["index_at"] = list(at)
        return m

    def task_metrics(self, m: dict, where: str) -> None:
        """Check the :data:`TASK_METRICS` settings present in ``m`` (in place: floats)."""
        for key in ("control", "step_response"):
            if key in m and not isinstance(m[key], bool):
                self.fail(f"{where}.{key}", f"{m[key]!r} must be true or false")
        for key in ("learn_after", "learn_window"):
            if key in m:
                self.integer(m, key, where, 0, low=0)
        for key, low, open_ in (("settling_band", 0.0, True), ("learn_threshold", 0.0, False),
                                ("recovery_threshold", 0.0, True)):
            if key in m:
                x = m[key]
                if (isinstance(x, bool) or not isinstance(x, (int, float))
                        or not (x > low if open_ else x >= low)):
                    self.fail(f"{where}.{key}", f"{x!r} must be a number "
                                                f"{'>' if open_ else '>='} {low:g}")
                m[key] = float(x)
        if "recovery_at" in m:
            at = m["recovery_at"]
            if (not isinstance(at, list) or not all(isinstance(t, int) and not isinstance(t, bool)
                                                     and t >= 0 for t in at)):
                self.fail(f"{where}.recovery_at", f"{at!r} must be a list of ticks >= 0")
            if at and "recovery_threshold" not in m:
                self.fail(f"{where}.recovery_at", "needs recovery_threshold > 0: the error "
                                                  "the output must get back under")
        for key, meaning in (("u_limits", "the plant's action limits, physical units"),
                             ("band", "a band of the first output, physical units")):
            if key in m:
                m[key] = self._interval(m[key], f"{where}.{key}", meaning)

    def _interval(self, value, where: str, meaning: str) -> list[float]:
        """``value`` as ``[low, high]`` floats with ``low < high``, else a failure naming it."""
        if (not isinstance(value, list) or len(value) != 2
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                           for x in value) or not value[0] < value[1]):
            self.fail(where, f"{value!r} must be [low, high] with low < high ({meaning})")
        return [float(x) for x in value]

    def report(self, table: dict, where: str = "[report]") -> dict:
        """The ``[report]`` options, defaults filled in (:data:`REPORT_DEFAULT`)."""
        self.keys(table, set(REPORT_DEFAULT), where)
        out = dict(REPORT_DEFAULT) | table
        cols = out["columns"]
        if not isinstance(cols, list) or not cols or not all(isinstance(c, str) for c in cols):
            self.fail(f"{where}.columns", f"{cols!r} must be a non-empty list of column names")
        for c in cols:
            if c not in COLUMNS and not c.startswith(("median:", "setting:")):
                self.fail(f"{where}.columns", f"{c!r} is unknown: choose from {list(COLUMNS)} "
                                              "or 'median:<metric>' or 'setting:<name>'")
        if out["diverged"] not in DIVERGED_RULES:
            self.fail(f"{where}.diverged", f"{out['diverged']!r} is unknown: choose one of "
                                           f"{list(DIVERGED_RULES)}")
        if not isinstance(out["subject"], str):
            self.fail(f"{where}.subject", f"{out['subject']!r} must be a controller label")
        against = out["against"]
        if not isinstance(against, list) or not all(isinstance(c, str) for c in against):
            self.fail(f"{where}.against", f"{against!r} must be a list of controller labels")
        out["columns"] = list(cols)
        return out
