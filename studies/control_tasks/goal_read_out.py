"""The goal read-out (``motor_from_goal``): the fully connected motor area also reads the goal it
is shown, ``v_a = W_ar v_r + W_ap v_p + W_ag r``, on TUNING seeds and draws only.  Line 8's
hindsight targets then teach the action for the goal as well as for the activity, so a new
set point needs no relearning of the whole read-out.

Variants: without the goal (the default before), the goal in Algorithm 2 only (where the action
reads the perception), and the goal in Algorithms 2 and 3.  Figures are medians over seeds
1000-1002 of the mean absolute error over the last half of each control task of
:mod:`studies.control_tasks.scan`, and over the 500 ticks after a 1 V input load on five
textbook plants (:data:`LOADS`), and over random-network tuning draws 1000-1059 of the last 100
of 3000 ticks on the paper's sine (with the share below 0.01).  The rule: that of
:mod:`studies.control_tasks.regularizer` (:func:`~studies.control_tasks.regularizer.verdict`,
the lowest geometric mean over the eight control tasks of the error over the baseline's, the
random-network medians within 1.5 times and shares below 0.01 within 0.05 of the baseline's),
with a veto written after a first prototype had been run on these tasks: a variant that fails
a tuning task (an error above the reference's amplitude) where the baseline does not is out,
as the control-task issue asks for no failure.  Run from the repository's root::

    python -m studies.control_tasks.goal_read_out --out studies/control_tasks/goal_read_out.md

Examples
--------
>>> sorted(VARIANTS)
['goal, Algorithm 2', 'goal, Algorithms 2 and 3', 'without the goal']
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.seeding import seed_streams
from studies.command import run_study
from studies.control_tasks.regularizer import REGIMES, verdict
from studies.control_tasks.scan import TASKS

#: ``motor_from_goal`` per variant; ``"3"`` also for Algorithm 3 (never through a dead time).
VARIANTS = {"without the goal": False, "goal, Algorithm 2": None,
            "goal, Algorithms 2 and 3": True}
SEEDS = (1000, 1001, 1002)
DRAWS = tuple(range(1000, 1060))
#: Plants of the load task: a step of 1 V at the input at 250 s on a square wave (+-0.5, the
#: tank 0.5 +- 0.2), as ``comparisons/tasks-disturbance.toml``.
LOADS = ("first-order-lag", "second-order", "integrator-lag", "non-minimum-phase", "tank")
BASELINE = "without the goal"
#: The tasks of the rule: the seven of the scan and the first-order-lag load.
RULE_TASKS = list(TASKS) + ["first-order-lag-load"]


def controller(plant, seed, goal: bool | None):
    """The registry's ``idrnn`` for ``plant`` with ``motor_from_goal = goal`` where the form
    reads the perception (``None``: the default)."""
    params = {}
    if goal is not None and ic.IDRNN.resolve({}, plant=plant).get("motor_from_perception"):
        params["motor_from_goal"] = goal
    return ic.controllers.make("idrnn", seed=seed, plant=plant, **params)


def error(plant_name: str, reference, steps: int, seed: int, make: Callable, *, last: int,
          plant_params: dict | None = None) -> float:
    """Mean absolute error over the last ``last`` ticks (``inf`` if the run did not finish)
    of ``make(plant, controller_seed)``."""
    ss = seed_streams(seed)
    plant = ic.plants.make(plant_name, seed=ss[0], **(plant_params or {}))
    run = ic.simulate(plant, make(plant, ss[1]), reference, steps)
    return run.mae(last=last) if run.finished else float("inf")


def load_reference(plant_name: str):
    """The load task's square wave."""
    if plant_name == "tank":
        return ic.targets.square_wave(period=2000, amplitude=0.2, offset=0.5)
    return ic.targets.square_wave(period=2000, amplitude=0.5)


def measure(make: Callable) -> dict[str, list[float]]:
    """Each task's errors over the seeds and each regime's over the draws, for the controller
    ``make(plant, seed)`` makes."""
    out = {name: [error(p, ref, n, s, make, last=n // 2) for s in SEEDS]
           for name, (p, ref, n) in TASKS.items()}
    for p in LOADS:
        out[f"{p}-load"] = [error(p, load_reference(p), 3000, s, make, last=500,
                                  plant_params={"load": 1.0, "load_time": 250.0})
                            for s in SEEDS]
    for regime in REGIMES:
        out[regime] = [error(regime, ic.targets.sine(period=100), 3000, d, make, last=100)
                       for d in DRAWS]
    return out


class ByPlant:
    """The registry's ``idrnn`` for a plant and a seed with ``given`` and the parameters
    ``rule(label, resolved)`` gives for ``resolved``, the plant's resolved parameters with
    ``given`` (so a variant can depend on the algorithm or the ``delay`` a plant runs with)."""

    def __init__(self, rule: Callable[[str, dict], dict], label: str, **given):
        self.rule, self.label, self.given = rule, label, given

    def __call__(self, plant, seed):
        resolved = ic.IDRNN.resolve(self.given, plant=plant)
        return ic.controllers.make("idrnn", seed=seed, plant=plant,
                                   **(self.rule(self.label, resolved) | self.given))


def by_variant(jobs: int, labels: Sequence[str], args: Sequence, *measures: Callable
               ) -> tuple[dict, ...]:
    """Each of ``measures`` mapped over ``args`` (one per variant of ``labels``) on ``jobs``
    processes: per measure, ``{label: its result}``.

    Examples
    --------
    >>> by_variant(1, ["a", "b"], [1, 2], abs, str)
    ({'a': 1, 'b': 2}, {'a': '1', 'b': '2'})
    """
    with ProcessPoolExecutor(jobs) as pool:
        return tuple(dict(zip(labels, pool.map(fn, args), strict=True)) for fn in measures)


def oscillator_errors(make: Callable) -> list[float]:
    """The linear oscillator's errors over the last 100 of 3000 ticks of the paper's sine on
    :data:`DRAWS`, of the controller ``make(plant, seed)`` makes."""
    return [error("linear-oscillator", ic.targets.sine(period=100), 3000, d, make, last=100)
            for d in DRAWS]


def delayed_errors(make: Callable) -> list[float]:
    """``rnn-delayed``'s errors over the last 100 of 6000 ticks of the paper's sine on draws
    1000-1019, of the controller ``make(plant, seed)`` makes (Algorithm 3 with ``delta`` 55 in
    the studies' checks)."""
    return [error("rnn-delayed", ic.targets.sine(period=100), 6000, d, make, last=100)
            for d in DRAWS[:20]]


def long_horizon_rows(oscillator: dict[str, list[float]],
                      delayed: dict[str, list[float]]) -> list[str]:
    """The two long-horizon checks' tables (:func:`check_rows`): the linear oscillator at
    ``delay`` 20 (:func:`oscillator_errors`) and ``rnn-delayed`` with ``delta`` 55
    (:func:`delayed_errors`), a blank line between them."""
    return (check_rows("linear oscillator, delay 20 (draws 1000-1059)", 0.01, oscillator)
            + [""] + check_rows("rnn-delayed, Algorithm 3 with delta 55 (draws 1000-1019)",
                                0.05, delayed))


def check_rows(title: str, threshold: float, errors: dict[str, list[float]]) -> list[str]:
    """A check's table: each variant's median, share below ``threshold`` and largest error.

    Examples
    --------
    >>> check_rows("x", 0.01, {"a": [0.001, 0.02]})[2]
    '| a | 0.0105 | 0.50 | 0.02 |'
    """
    lines = [f"| {title} | median | below {threshold} | largest |", "|---|---|---|---|"]
    for label, e in errors.items():
        lines.append(f"| {label} | {np.median(e):.3g} | {np.mean(np.array(e) < threshold):.2f}"
                     f" | {max(e):.3g} |")
    return lines


def score(results: dict, label: str, baseline: str) -> float:
    """The geometric mean over :data:`RULE_TASKS` of ``label``'s median error over
    ``baseline``'s."""
    return float(np.exp(np.mean(np.log([np.median(results[label][t])
                                        / np.median(results[baseline][t])
                                        for t in RULE_TASKS]))))


def task_rows(results: dict[str, dict[str, list[float]]]) -> list[str]:
    """The table's head and one row per task: each variant's median (a random regime's with
    its share below 0.01, a failed task marked)."""
    labels = list(results)
    rows = ["| task | " + " | ".join(labels) + " |", "|---" * (len(labels) + 1) + "|"]
    for t in results[labels[0]]:
        cells = []
        for label in labels:
            e = results[label][t]
            cell = f"{np.median(e):.3g}"
            if t in REGIMES:
                cell += f" ({np.mean(np.array(e) < 0.01):.2f})"
            elif fails(e, t):
                cell += " (fails)"
            cells.append(cell)
        rows.append(f"| {t} | " + " | ".join(cells) + " |")
    return rows


def amplitude(task: str) -> float:
    """The reference's amplitude of a task (the failure threshold)."""
    return 0.2 if task.startswith("tank") else (0.5 if task.endswith("-load") else 1.0)


def fails(errors: list[float], task: str) -> bool:
    """Whether the median error of a task is above its reference's amplitude."""
    return float(np.median(errors)) > amplitude(task)


def choose(results: dict[str, dict[str, list[float]]]) -> str:
    """The module's rule on ``{variant: measure(...)}``.

    Examples
    --------
    >>> base = {"a": [1.0], "b-load": [0.1], "rnn-converging": [0.0]}
    >>> choose({"without the goal": base, "x": base | {"a": [0.5], "b-load": [0.9]}})
    'without the goal'
    """
    base = results[BASELINE]
    kept = {label: r for label, r in results.items()
            if label == BASELINE or not any(fails(r[t], t) and not fails(base[t], t)
                                            for t in r if t not in REGIMES)}
    summary = {}
    for label, r in kept.items():
        tasks = [float(np.median(r[t])) for t in RULE_TASKS if t in r]
        regimes = [(float(np.median(r[g])), float(np.mean(np.array(r[g]) < 0.01)))
                   for g in REGIMES if g in r]
        summary["default" if label == BASELINE else label] = (tasks, regimes)
    chosen = verdict(summary)
    return BASELINE if chosen == "default" else chosen


def table() -> str:
    """The study's table and verdict (Markdown)."""
    results = {label: measure(lambda plant, seed, goal=goal: controller(plant, seed, goal))
               for label, goal in VARIANTS.items()}
    rows = task_rows(results)
    rows.append("| geometric mean over the eight rule tasks, against the baseline | "
                + " | ".join(f"{score(results, label, BASELINE):.2f}" for label in VARIANTS)
                + " |")
    return "\n".join(rows) + f"\n\nBy the rule: {choose(results)}.\n"


def report(args) -> str:
    """The study's Markdown."""
    return ("The goal read-out (`motor_from_goal`), TUNING seeds and draws only.\n"
            "Made by `python -m studies.control_tasks.goal_read_out`.  Medians over seeds "
            "1000-1002 (the random regimes: draws 1000-1059, with the share below 0.01); "
            "the eight rule tasks are the seven of the scan and the first-order-lag load.  "
            "The rule and its veto: the module docstring.\n\n" + table())


def main(argv=None) -> None:
    run_study(__doc__, report, argv)


if __name__ == "__main__":
    main()
