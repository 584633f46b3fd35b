"""Algorithm 3's motor forgetting factor ``lambda_a`` beyond the short horizon, on TUNING
seeds, tasks and draws only.

Line 9 fits the action read out of the activity to line 8's targets with ``lambda_a`` 0.9 in
every form, the paper's value, never measured where Algorithm 3 plans the reference's moves
(``future_moves``, beyond the short horizon).  ``studies/control_tasks/heating_tank_error.md``
finds the heating tank's index above NEPSAC's in the holds after its two steps, where the
flow keeps swinging (a probe in scratch, seed 1000: after the rise to 35 degC the output still
swings about 0.3 degC with a period of about 60 ticks, the flow between 2.8 and 4.2 L/min).
A probe in scratch before this study (the heating tank's seeds 1000-1004): ``lambda_a`` 0.8
read 0.488, 0.95 read 0.497, against 0.515 at 0.9; line 8's pseudo-inverse damped
(``motor_damping`` 0.01 to 0.1) read 0.515.

The variable: ``lambda_a`` where Algorithm 3 runs beyond the short horizon, 0.9 (the default)
and 0.8, 0.85 and 0.95.  The tasks, checks and heating-tank seeds are those of
:mod:`studies.control_tasks.scaled_moves`.

The rule, written before this study's run: a ``lambda_a`` is admissible when none of its runs
fails, each task's median is within
:data:`~studies.control_tasks.integral_action.TASK_MARGIN` of 0.9's, the median recovery time
after the non-minimum-phase load is at most ``TASK_MARGIN`` times 0.9's and each check's share
below its threshold is at least 0.9's; the chosen ``lambda_a`` is the admissible one of the
lowest median heating-tank index, if at most :data:`~studies.control_tasks.delayed_tau.GAIN`
of 0.9's; else 0.9.  Run from the repository's root::

    python -m studies.control_tasks.delayed_lambda_a \\
        --out studies/control_tasks/delayed_lambda_a.md --jobs 2

Examples
--------
>>> LAMBDAS[0], len(CASES)
(0.9, 7)
"""

from __future__ import annotations

from studies.command import run_study
from studies.control_tasks import sweep
from studies.control_tasks.delayed_tau import CASES, GAIN, SEEDS, TANK_SEEDS
from studies.control_tasks.integral_action import TASK_MARGIN
from studies.control_tasks.mu_perception import arguments
from studies.control_tasks.output_offset import CHECKS, ParameterRuns

#: The values of ``lambda_a`` beyond the short horizon, the default first (the baseline).
LAMBDAS = (0.9, 0.8, 0.85, 0.95)
RUNS = ParameterRuns("lambda_a")


def admissible(results: dict, lam: float) -> bool:
    """The rule's conditions against 0.9 (:func:`~studies.control_tasks.sweep.kept`)."""
    return sweep.kept(results, lam, LAMBDAS[0], CASES, CHECKS, TASK_MARGIN)


def choose(results: dict) -> float:
    """The module's rule: the admissible ``lambda_a`` of the lowest median heating-tank index,
    if at most ``GAIN`` of 0.9's; else 0.9."""
    return sweep.lowest_tank(results, LAMBDAS, admissible, GAIN)


def rows(results: dict) -> list[str]:
    """The table: per task each value's median, the recovery, the checks, the heating tank and
    the verdict."""
    return sweep.table(results, LAMBDAS, [f"lambda_a {v:g}" for v in LAMBDAS], cases=CASES,
                       checks=CHECKS, tank_seeds=TANK_SEEDS,
                       verdict=f"admissible (no failure, each task and the recovery within "
                               f"{TASK_MARGIN} of lambda_a 0.9's, the checks' shares kept)",
                       admissible=lambda v: admissible(results, v))


def report(args) -> str:
    """The study's Markdown: the medians, the checks, the verdict."""
    results = sweep.measure(LAMBDAS, args.jobs, run=RUNS.run, cases=CASES, seeds=SEEDS,
                            check=RUNS.check, checks=CHECKS, tank=RUNS.tank,
                            tank_seeds=TANK_SEEDS)
    return sweep.page("Algorithm 3's lambda_a beyond the short horizon", "delayed_lambda_a",
                      rows(results), f"lambda_a {choose(results):g}", SEEDS)


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
