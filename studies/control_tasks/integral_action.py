"""Integral action (``integral_gain``, ``integral_zone``), on TUNING seeds and draws only.

The default IDRNN holds a set point with a small offset of one sign where its learned inverse
is not exact: on the first-order lag whose gain drifts by 0.2 % a second (the test family's
drift task, here on tuning seeds) about 2e-5 in normalised units, where a PID's integrator
reaches 1e-6.  :mod:`ideomotor_ctrl.controllers.idrnn.integral` runs the tick on ``r + z``,
``z`` the sum of ``integral_gain (r - y)`` over the ticks whose error lies within
``integral_zone`` (conditional integration).  A prototype around the registry's IDRNN
(scratch; the reference shifted outside it, integrating from tick 0) came first, on the tasks of
:mod:`studies.control_tasks.reference_trajectory` and the drift task, seeds 1000-1004: with a
zone of 0.005-0.01 and gains 0.01-0.1 the drift's error fell 2 to 50-fold and the other 23
tasks moved by at most 12 %; without a zone (:mod:`studies.control_tasks.scan`'s outer
integral, gains 0.003-0.03) every set-point task was 1.4 to over 1000 times worse.

The rule, written before this study's first run: a variant is admissible when it meets
:func:`studies.control_tasks.mu_with_goal.admissible`'s conditions on the random regimes and on
failures, keeps every task's median within :data:`TASK_MARGIN` of the default's (the twelve
control tasks of :mod:`studies.control_tasks.mu_perception`, the drift task and the linear
oscillator's and ``rnn-delayed``'s medians), and the chosen one is the admissible variant of
the lowest geometric mean over the twelve tasks and the drift task, if that is at most
:data:`~studies.control_tasks.mu_perception.MARGIN`.  A mechanism is wanted that removes the
offset and costs nothing elsewhere.  Run from the repository's root::

    python -m studies.control_tasks.integral_action \\
        --out studies/control_tasks/integral_action.md

Examples
--------
>>> VARIANTS["default"], DRIFT
({'integral_gain': 0.0}, 'first-order-lag-drift')
"""

from __future__ import annotations

import numpy as np

from studies.command import run_study
from studies.control_tasks.goal_read_out import (
    SEEDS,
    by_variant,
    delayed_errors,
    error,
    load_reference,
    long_horizon_rows,
    measure,
    oscillator_errors,
    task_rows,
)
from studies.control_tasks.mu_perception import MARGIN, TASKS, arguments
from studies.control_tasks.mu_with_goal import admissible, idrnn_with
from studies.control_tasks.regularizer import REGIMES

#: The variants; ``"default"``: the IDRNN before this study (no integral action), pinned so that
#: the study reruns as it ran.
VARIANTS = {"default": {"integral_gain": 0.0},
            "gain 0.03, zone 0.005": {"integral_gain": 0.03, "integral_zone": 0.005},
            "gain 0.03, zone 0.01": {"integral_gain": 0.03, "integral_zone": 0.01},
            "gain 0.1, zone 0.005": {"integral_gain": 0.1, "integral_zone": 0.005},
            "gain 0.1, zone 0.01": {"integral_gain": 0.1, "integral_zone": 0.01}}
#: The drift task (the first-order lag, its gain drifting by 0.2 % a second) and the tasks
#: of the score.
DRIFT = "first-order-lag-drift"
SCORED = TASKS + [DRIFT]
#: The most any task's median may be, over the default's, in an admissible variant.
TASK_MARGIN = 1.05


def _measure(params: dict) -> dict[str, list[float]]:
    make = idrnn_with(params)
    out = measure(make)
    out[DRIFT] = [error("first-order-lag", load_reference("first-order-lag"), 3000, s, make,
                        last=500, plant_params={"gain_drift": 0.002}) for s in SEEDS]
    return out


def _oscillator(params: dict) -> list[float]:
    return oscillator_errors(idrnn_with({"delay": 20, "lambda_f": 0.995} | params))


def _delayed(params: dict) -> list[float]:
    return delayed_errors(idrnn_with({"delay": 55, "dead_time": 0} | params))


def score(results: dict, label: str) -> float:
    """The geometric mean over :data:`SCORED` of ``label``'s median over the default's."""
    return float(np.exp(np.mean(np.log([np.median(results[label][t])
                                        / np.median(results["default"][t])
                                        for t in SCORED]))))


def within(results: dict, label: str) -> bool:
    """Whether every task's median of ``label`` (the regimes apart) is within
    :data:`TASK_MARGIN` of the default's.

    Examples
    --------
    >>> within({"default": {"t": [1.0]}, "x": {"t": [1.06]}}, "x")
    False
    """
    return all(np.median(v) <= TASK_MARGIN * np.median(results["default"][t])
               for t, v in results[label].items() if t not in REGIMES)


def choose(results: dict) -> str:
    """The module's rule on ``{variant: errors}`` (the regimes, the tasks and the checks).

    Examples
    --------
    >>> from studies.control_tasks.regularizer import REGIMES
    >>> base = {t: [1.0] for t in SCORED} | {g: [1e-6] for g in REGIMES}
    >>> choose({"default": base, "x": base | {DRIFT: [0.01]}})
    'x'
    >>> choose({"default": base, "x": base | {DRIFT: [0.01], TASKS[0]: [1.1]}})
    'default'
    """
    best, best_score = "default", MARGIN
    for label in results:
        if label != "default" and admissible(results, label) and within(results, label):
            s = score(results, label)
            if s <= best_score:
                best, best_score = label, s
    return best


def with_checks(errors: dict, oscillator: dict, delayed: dict) -> dict:
    """Each variant's errors with the two long-horizon checks, as the rule judges them."""
    return {label: errors[label] | {"linear-oscillator": oscillator[label],
                                    "rnn-delayed": delayed[label]} for label in errors}


def verdict_rows(errors: dict, judged: dict) -> list[str]:
    """The table's rows under the tasks: each variant's :func:`score` and whether it is
    admissible (``judged``: :func:`with_checks`).

    Examples
    --------
    >>> from studies.control_tasks.regularizer import REGIMES
    >>> base = {t: [1.0] for t in SCORED} | {g: [1e-6] for g in REGIMES}
    >>> verdict_rows({"default": base}, {"default": base})[0].endswith("| 1.00 |")
    True
    """
    return ["| geometric mean over the twelve tasks and the drift, against the default | "
            + " | ".join(f"{score(errors, v):.2f}" for v in errors) + " |",
            f"| admissible (regimes, failures, every median within {TASK_MARGIN} of the "
            "default's, the checks below included) | " + " | ".join(
                "yes" if v == "default" or (admissible(judged, v) and within(judged, v))
                else "no" for v in errors) + " |"]


def report(args) -> str:
    """The study's Markdown: each task's median per variant, the scores, the verdict and the
    long-horizon checks."""
    results, oscillator, delayed = by_variant(args.jobs, VARIANTS, list(VARIANTS.values()),
                                              _measure, _oscillator, _delayed)
    judged = with_checks(results, oscillator, delayed)
    rows = task_rows(results) + verdict_rows(results, judged)
    return ("Integral action, TUNING seeds and draws only.\n"
            "Made by `python -m studies.control_tasks.integral_action`.  Medians over seeds "
            "1000-1002 (the random regimes: draws 1000-1059, with the share below 0.01; the "
            "paper's figures 0.0006 / 0.0046 / 0.0017).  The rule: the module docstring.\n\n"
            + "\n".join(rows) + "\n\n" + "\n".join(long_horizon_rows(oscillator, delayed))
            + f"\n\nBy the rule: {choose(judged)}.\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
