"""The weight of the scaled moves in [15] (the IDRNN's ``scaled_weight``, then a module
constant), on TUNING seeds, tasks and draws only.

:mod:`studies.control_tasks.scaled_moves` measured [15] reading the moves scaled by where the
action stood, ``c du`` with ``c = (u[t - 1] - ubar) / h``: the heating tank from 0.516 to
0.500 (seeds 1000-1009), every textbook task kept, but ``rnn-delayed`` at ``delta`` 55 (draws
1000-1019) from 11 to 10 draws below 0.05 and its median from 0.0385 to 0.0609, so they stayed
off.  There the plant's dead time of 50 ticks leaves the last 50 of the horizon's 55 moves
without an effect on ``y[t + 55]``, and the scaled moves add 55 weights to fit.  A regressor
scaled by ``s`` has ``s^2`` times the prior variance of its weight in RLS and ``1 / s^2`` times
its regularisation (``mu_f``): with ``c = s (u[t - 1] - ubar) / h`` the fit uses the scaled
moves only where the data ask for them.

Probes in scratch before this study (``rnn-delayed`` at ``delta`` 55, draws 1000-1019; the
heating tank, seeds 1000-1009): ``s`` 0.3 kept 11 draws below 0.05 (median 0.0298; draw 1011
0.019 at ``s`` 0, 0.109 at 1, 0.013 at 0.3) and read a heating-tank index of 0.494; ``s`` 0.5
read 0.4996.  The two draws ``s = 1`` made worst (1000: 0.46 to 1.55, 1014: 0.15 to 1.43)
keep their action range at +-10 to the end, so no jump of ``h`` explains them.  The IDRNN
shown the reference 20 ticks ahead (``preview = 20``, the index's delay, its ``delay`` 17
kept) read 0.515 against 0.516: the three ticks by which the default aims early under the
heating tank's announced timing do not matter.

The variable: ``scaled_weight`` ``s``, 0 (the scaled moves off, the default then, the baseline)
and 0.1, 0.2, 0.3 and 0.5.  The tasks, checks and heating-tank seeds are those of
:mod:`studies.control_tasks.scaled_moves`.

The rule, written before this study's run: a weight is admissible when none of its runs fails,
each task's median is within :data:`~studies.control_tasks.integral_action.TASK_MARGIN` of the
baseline's, the median recovery time after the non-minimum-phase load is at most
``TASK_MARGIN`` times the baseline's and each check's share below its threshold is at least the
baseline's; the chosen weight is the admissible one of the lowest median heating-tank index, if
at most :data:`~studies.control_tasks.delayed_tau.GAIN` of the baseline's; else 0 (off).  Run
from the repository's root::

    python -m studies.control_tasks.scaled_weight \\
        --out studies/control_tasks/scaled_weight.md --jobs 2

Examples
--------
>>> WEIGHTS[0], len(CASES)
(0.0, 7)
"""

from __future__ import annotations

from studies.command import run_study
from studies.control_tasks import sweep
from studies.control_tasks.delayed_tau import CASES, GAIN, SEEDS, TANK_SEEDS
from studies.control_tasks.integral_action import TASK_MARGIN
from studies.control_tasks.mu_perception import arguments
from studies.control_tasks.output_offset import CHECKS, ParameterRuns

#: The scaled moves' weights, 0 (off, the default) first (the baseline).
WEIGHTS = (0.0, 0.1, 0.2, 0.3, 0.5)


RUNS = ParameterRuns("scaled_weight")


def admissible(results: dict, weight: float) -> bool:
    """The rule's conditions against the baseline (:func:`~studies.control_tasks.sweep.kept`)."""
    return sweep.kept(results, weight, WEIGHTS[0], CASES, CHECKS, TASK_MARGIN)


def choose(results: dict) -> float:
    """The module's rule: the admissible weight of the lowest median heating-tank index, if at
    most ``GAIN`` of the baseline's; else 0."""
    return sweep.lowest_tank(results, WEIGHTS, admissible, GAIN)


def rows(results: dict) -> list[str]:
    """The table: per task each weight's median, the recovery, the checks, the heating tank
    and the verdict."""
    labels = ["off"] + [f"weight {w:g}" for w in WEIGHTS[1:]]
    return sweep.table(results, WEIGHTS, labels, cases=CASES, checks=CHECKS,
                       tank_seeds=TANK_SEEDS,
                       verdict=f"admissible (no failure, each task and the recovery within "
                               f"{TASK_MARGIN} of off's, the checks' shares kept)",
                       admissible=lambda w: admissible(results, w))


def page(args, seeds, subject: str, module: str) -> str:
    """A study's Markdown for the tasks' ``seeds``: the medians, the checks, the verdict."""
    results = sweep.measure(WEIGHTS, args.jobs, run=RUNS.run, cases=CASES, seeds=seeds,
                            check=RUNS.check, checks=CHECKS, tank=RUNS.tank,
                            tank_seeds=TANK_SEEDS)
    chosen = choose(results)
    return sweep.page(subject, module, rows(results),
                      f"the scaled moves at weight {chosen:g}" if chosen else
                      "the scaled moves off", seeds)


def report(args) -> str:
    """The study's Markdown: the medians, the checks, the verdict."""
    return page(args, SEEDS, "The weight of the scaled moves in [15]", "scaled_weight")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
