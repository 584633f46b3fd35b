"""The sweep the studies of Algorithm 3's constants share: each value of one variable on the
tuning tasks, the long-horizon checks and the heating tank, run in a process pool and grouped
by value, and the medians, shares and table rows their rules and reports read.

A task run returns its error, or ``(error, recovery time)`` where the study reads the load's
recovery (:func:`~studies.control_tasks.output_offset.task_run`).

Examples
--------
>>> results = {"runs": {(1, "fopdt", "sine"): [(0.2, 1.0), (0.4, 3.0)]},
...            "checks": {(1, 0): [0.001, 0.5]}, "tank": {1: [0.5, 0.6, 0.7]}}
>>> median(results, 1, "fopdt", "sine"), tank_index(results, 1)
(0.30000000000000004, 0.6)
>>> share(results, 1, 0, (("a check", "linear-oscillator", {}, 3000, (0, 1), 0.01),))
0.5
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor

import numpy as np


def measure(values: Sequence, jobs: int, *, run: Callable, cases: Sequence, seeds: Sequence,
            check: Callable | None = None, checks: Sequence = (), tank: Callable | None = None,
            tank_seeds: Sequence = ()) -> dict:
    """Every run of every value: ``run((value, plant, kind, seed))`` for the ``cases`` (pairs
    of plant and task kind) and ``seeds``, ``check((value, index, draw))`` for each check's
    draws (a check: ``(name, plant, parameters, ticks, draws, threshold)``) and ``tank((value,
    seed))`` for ``tank_seeds``, in ``jobs`` processes; ``{"runs": {(value, plant, kind):
    [run]}, "checks": {(value, index): [error]}, "tank": {value: [index]}}``."""
    runs = [(v, p, k, s) for v in values for p, k in cases for s in seeds]
    draws = [(v, i, d) for v in values for i, c in enumerate(checks) for d in c[4]]
    tanks = [(v, s) for v in values for s in tank_seeds] if tank is not None else []
    with ProcessPoolExecutor(jobs) as pool:
        done = list(pool.map(run, runs, chunksize=4))
        errors = list(pool.map(check, draws, chunksize=4)) if draws else []
        indices = list(pool.map(tank, tanks)) if tanks else []
    out: dict = {"runs": {}, "checks": {}, "tank": {}}
    for (v, p, k, _), r in zip(runs, done, strict=True):
        out["runs"].setdefault((v, p, k), []).append(r)
    for (v, i, _), e in zip(draws, errors, strict=True):
        out["checks"].setdefault((v, i), []).append(e)
    for (v, _), x in zip(tanks, indices, strict=True):
        out["tank"].setdefault(v, []).append(x)
    return out


def errors(results: dict, value, plant_name: str, kind: str) -> list[float]:
    """The errors of a value's runs on a task."""
    return [r[0] if isinstance(r, tuple) else r for r in results["runs"][value, plant_name, kind]]


def median(results: dict, value, plant_name: str, kind: str) -> float:
    """The median error of a value on a task."""
    return float(np.median(errors(results, value, plant_name, kind)))


def recovery(results: dict, value) -> float:
    """The median recovery time (s) after the non-minimum-phase load with a value."""
    return float(np.median([r for _, r in results["runs"][value, "non-minimum-phase", "load"]]))


def share(results: dict, value, index: int, checks: Sequence) -> float:
    """The share of a check's draws below its threshold with a value."""
    return float(np.mean(np.asarray(results["checks"][value, index]) < checks[index][5]))


def tank_index(results: dict, value) -> float:
    """The median heating-tank index with a value."""
    return float(np.median(results["tank"][value]))


def finite(results: dict, value, cases: Sequence, *, tank: bool = True) -> bool:
    """Whether every run of a value on the ``cases`` finished, and on the heating tank too
    where ``tank`` (a study that only reports the tank passes False)."""
    runs = [e for p, k in cases for e in errors(results, value, p, k)]
    return bool(all(np.isfinite(runs))
                and (not tank or all(np.isfinite(results["tank"].get(value, [])))))


def lowest_tank(results: dict, values: Sequence, admissible: Callable, gain: float):
    """The rule of the studies that judge by the heating tank: of ``values[1:]`` those
    ``admissible(results, value)``, the one of the lowest median heating-tank index if at most
    ``gain`` times the baseline's, ``values[0]``; else the baseline.

    Examples
    --------
    >>> results = {"tank": {0: [0.5], 1: [0.45], 2: [0.4]}}
    >>> lowest_tank(results, (0, 1, 2), lambda r, v: v != 2, 0.98)
    1
    """
    best, best_index = values[0], gain * tank_index(results, values[0])
    for value in values[1:]:
        if admissible(results, value) and tank_index(results, value) <= best_index:
            best, best_index = value, tank_index(results, value)
    return best


def kept(results: dict, value, base, cases: Sequence, checks: Sequence, margin: float) -> bool:
    """The conditions of the studies that weigh a value against the baseline ``base``: no
    failed run, each task's median and the non-minimum-phase load's median recovery within
    ``margin`` of the baseline's, each check's share below its threshold at least the
    baseline's."""
    return (finite(results, value, cases)
            and all(median(results, value, p, k) <= margin * median(results, base, p, k)
                    for p, k in cases)
            and recovery(results, value) <= margin * recovery(results, base)
            and all(share(results, value, i, checks) >= share(results, base, i, checks)
                    for i in range(len(checks))))


def table(results: dict, values: Sequence, labels: Sequence[str], *, cases: Sequence,
          checks: Sequence, tank_seeds: Sequence[int], verdict: str,
          admissible: Callable) -> list[str]:
    """The rows of a study judged by :func:`kept`: per task each value's median, the load's
    recovery, the checks, the heating tank over ``tank_seeds`` and the ``verdict`` row of
    ``admissible(value)``."""
    return (header(labels) + task_rows(results, values, cases) + [recovery_row(results, values)]
            + check_rows(results, values, checks)
            + [tank_row(results, values, "median index at 50 000 ticks (degC, seeds "
                                         f"{tank_seeds[0]}-{tank_seeds[-1]})"),
               verdict_row(verdict, values, admissible)])


def header(labels: Sequence[str]) -> list[str]:
    """The table's head: the columns plant and task, then one per label."""
    return ["| plant | task | " + " | ".join(labels) + " |", "|---|---|" + "---|" * len(labels)]


def verdict_row(text: str, values: Sequence, admissible: Callable) -> str:
    """The row of the rule's conditions: ``yes`` for the baseline ``values[0]``, else whether
    ``admissible(value)``."""
    return (f"| {text} | | " + " | ".join(
        "yes" if v == values[0] or admissible(v) else "no" for v in values) + " |")


def task_rows(results: dict, values: Sequence, cases: Sequence) -> list[str]:
    """The rows of the tasks: per task each value's median."""
    return [f"| {p} | {k} | " + " | ".join(f"{median(results, v, p, k):.3g}" for v in values)
            + " |" for p, k in cases]


def check_rows(results: dict, values: Sequence, checks: Sequence) -> list[str]:
    """The rows of the checks: per check each value's median and share below its threshold."""
    return [f"| {c[0]} | median (share below {c[5]:g}) | " + " | ".join(
        f"{np.median(results['checks'][v, i]):.3g} ({share(results, v, i, checks):.2f})"
        for v in values) + " |" for i, c in enumerate(checks)]


def recovery_row(results: dict, values: Sequence) -> str:
    """The row of the median recovery after the non-minimum-phase load."""
    return ("| non-minimum-phase | load, median recovery time to 0.05 (s) | "
            + " | ".join(f"{recovery(results, v):.3g}" for v in values) + " |")


def tank_row(results: dict, values: Sequence, label: str) -> str:
    """The row of the heating tank's median index, ``label`` its second cell."""
    return (f"| heating tank | {label} | "
            + " | ".join(f"{tank_index(results, v):.3g}" for v in values) + " |")


def page(subject: str, module: str, rows: Sequence[str], verdict: str,
         seeds: Sequence[int]) -> str:
    """A sweep study's Markdown: what it varies (``subject``), the command of ``module``, its
    table ``rows`` and the rule's ``verdict``, the medians taken over ``seeds``.

    Examples
    --------
    >>> text = page("A gain", "gain", ["| a |"], "gain 1", range(1000, 1010))
    >>> text.splitlines()[0], text.splitlines()[-1]
    ('A gain, TUNING seeds, tasks and draws only.', 'By the rule: gain 1.')
    """
    return (f"{subject}, TUNING seeds, tasks and draws only.\nMade by `python -m "
            f"studies.control_tasks.{module}`.  Medians over seeds {seeds[0]}-{seeds[-1]} of the "
            "mean absolute error (set points and sine: the last 1000 of 2000 ticks; the load: "
            "the last 500 of 3000, the load at tick 2500).  The rule: the module docstring.\n\n"
            + "\n".join(rows) + f"\n\nBy the rule: {verdict}.\n")


__all__ = ["check_rows", "errors", "finite", "header", "kept", "lowest_tank", "measure",
           "median", "page", "recovery", "recovery_row", "share", "table", "tank_index",
           "tank_row", "task_rows", "verdict_row"]
