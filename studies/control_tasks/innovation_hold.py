"""How long the reference holds still before line 8 feeds the output disturbance back
(``move_plan.INNOVATION_HOLD``), on TUNING seeds, tasks and draws only.

With ``future_moves`` line 8 aims at ``r - d``, ``d`` the low-passed error of the future
read-out at its horizon, once the reference has held still ``INNOVATION_HOLD`` horizons
(``delay`` ticks each; 10 since the option was made, never measured): after a set-point change
the read-out's error is the model's own, not a load's.  The hold also gates the walk of the
output's offset (``studies/control_tasks/output_offset.md``).

A probe in scratch before this study, on the heating tank's seeds 1000-1004 (``delay`` 17; the
benchmark's holds last 225 ticks, so at 10 horizons the disturbance is fed back in each hold's
last 55 ticks), read these median indices at 50 000 ticks (degC): hold 1, 0.566; 2, 0.521; 5,
0.518; 7, 0.506; 10, 0.515; 100 (never fed back there), 0.499; with the offset's walk at 0 and
the hold at 10, 0.515 again (the offset never walks there).  The seeds did not agree: from 10 to
100, two fell by 0.013-0.018, two rose by 0.006.  That is what this study measures, with the
tuning tasks the hold also acts on.

The variable: the hold, 5, 10 (the default) or 20 horizons.  At 20 the 300-tick set points of
the steps tasks are never fed back (``delay`` 15 and 18), nor the heating tank's holds; the
loads come 500 ticks into a hold, and are.  The tasks are those of the two textbook plants
where ``for_plant`` gives ``future_moves``, the fopdt and the non-minimum-phase plant, of
:mod:`studies.control_tasks.reference_trajectory` (set-point steps on reference seeds 11 and 12,
the sine and, on the non-minimum-phase plant only, the input load: the fopdt's load is a test
task), over seeds 1000-1009, and the heating tank's index at 50 000 ticks (seeds 1000-1009).
The long-horizon checks of the other studies (the linear oscillator, ``rnn-delayed``) follow a
sine, which never holds still: the hold cannot change them, and they are not run.

The rule, written before this study's run: a hold is admissible when none of its runs fails,
each task's median is within :data:`~studies.control_tasks.integral_action.TASK_MARGIN` of 10's,
and the median recovery time after the non-minimum-phase load is at most ``TASK_MARGIN`` times
10's; the chosen hold is the admissible one of the lowest median heating-tank index, if at most
:data:`~studies.control_tasks.delayed_tau.GAIN` of 10's; else 10.  Run from the repository's
root::

    python -m studies.control_tasks.innovation_hold \\
        --out studies/control_tasks/innovation_hold.md --jobs 2

Examples
--------
>>> HOLDS[0], [k for p, k in CASES if p == "fopdt"]
(10, ['steps-11', 'steps-12', 'sine'])
"""

from __future__ import annotations

from ideomotor_ctrl.controllers.idrnn import move_plan
from studies.command import run_study
from studies.control_tasks import sweep
from studies.control_tasks.delayed_tau import CASES, GAIN, SEEDS, TANK_SEEDS
from studies.control_tasks.future_moves import heating_tank
from studies.control_tasks.integral_action import TASK_MARGIN
from studies.control_tasks.mu_perception import arguments
from studies.control_tasks.output_offset import task_run

#: The holds (horizons), the default first (the baseline).
HOLDS = (10, 5, 20)


def run(args: tuple) -> tuple[float, float]:
    """``(error, recovery time)`` with ``INNOVATION_HOLD = hold`` on ``(hold, plant, kind,
    seed)`` (:func:`~studies.control_tasks.output_offset.task_run`)."""
    hold, plant_name, kind, seed = args
    move_plan.INNOVATION_HOLD = hold  # this worker's runs
    return task_run(plant_name, kind, seed)


def tank(args: tuple) -> float:
    """The heating tank's index at 50 000 ticks with ``INNOVATION_HOLD = hold`` on a seed."""
    hold, seed = args
    move_plan.INNOVATION_HOLD = hold
    return heating_tank({}, seed)


def admissible(results: dict, hold: int) -> bool:
    """The rule's conditions: no failed run, each task and the load's recovery within
    ``TASK_MARGIN`` of 10's medians."""
    base = HOLDS[0]
    return (sweep.finite(results, hold, CASES)
            and all(sweep.median(results, hold, p, k)
                    <= TASK_MARGIN * sweep.median(results, base, p, k) for p, k in CASES)
            and sweep.recovery(results, hold) <= TASK_MARGIN * sweep.recovery(results, base))


def choose(results: dict) -> int:
    """The module's rule: the admissible hold of the lowest median heating-tank index, if at
    most ``GAIN`` of 10's; else 10."""
    return sweep.lowest_tank(results, HOLDS, admissible, GAIN)


def rows(results: dict) -> list[str]:
    """The table: per task the median of each hold, the recovery, the heating tank and the
    verdicts."""
    return (sweep.header([f"hold {h}" for h in HOLDS])
            + sweep.task_rows(results, HOLDS, CASES) + [sweep.recovery_row(results, HOLDS)]
            + [sweep.tank_row(results, HOLDS, "median index at 50 000 ticks (degC, seeds "
                                              f"{TANK_SEEDS[0]}-{TANK_SEEDS[-1]})"),
               sweep.verdict_row("admissible (no failure, each task and the recovery within "
                                 f"{TASK_MARGIN} of hold 10's)", HOLDS,
                                 lambda h: admissible(results, h))])


def report(args) -> str:
    """The study's Markdown: the medians, the verdict."""
    results = sweep.measure(HOLDS, args.jobs, run=run, cases=CASES, seeds=SEEDS, tank=tank,
                            tank_seeds=TANK_SEEDS)
    return sweep.page("The hold before line 8 feeds the output disturbance back",
                      "innovation_hold", rows(results), f"hold {choose(results)} horizons",
                      SEEDS)


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
