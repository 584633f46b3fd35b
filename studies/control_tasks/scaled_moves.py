"""[15] reading the moves scaled by where the action stood (the IDRNN's ``scaled_weight``, then
a module constant), on TUNING seeds, tasks and draws only.

``studies/control_tasks/heating_tank_error.md`` measures the model line 8 plans with against
the heating tank's own output with the action held: 2.2 degC off where the flow is at 9.5-10
L/min, 1.1 at 7-9.5, 0.11-0.24 at 2.5-7.  The plant's static gain at 2 L/min is 25 times that
at 10 L/min, and ``W_fu du`` is one linear response to the moves.  With the scaled moves [15]
also reads ``c du``, ``c = (u[t - 1] - ubar) / h`` where the action stood before the moves
from its running mean ``ubar``, in half ranges ``h``: the response's first-order change with
the operating point (the module docstring of ``move_plan``).

Probes in scratch before this study (tuning seeds 1000-1009 for the tasks, 1000-1004 for the
heating tank): ``c`` from the middle of the action's range read a heating-tank index of 0.480
against 0.515 (every seed lower) and the recovery after the non-minimum-phase load 7.75 s
against 8.1, with the linear oscillator at ``delay`` 20 at 0.00173 (all 60 draws below 0.01)
and ``rnn-delayed`` at ``delta`` 55 at 0.0318 (0.55 below 0.05), but the fopdt's sine from
0.00558 to 0.0059: from the middle of the range, where a linear plant's action keeps near one
level, ``c du`` is nearly collinear with ``du``.  The same with the reference's planned moves
left unscaled: the sines 0.00585 and 0.0106 (from 0.0101); one scaled mean move in place of
``delta`` scaled moves: 0.00601 and 0.0109; the plan of the reference's moves scaled instead
(``W_ug`` on ``g`` and ``g c``): the heating tank 0.513, the non-minimum-phase sine 0.0135.
Centred on the running mean (this form): the heating tank 0.486, the fopdt's sine 0.00585, the
non-minimum-phase's 0.0103, every other task within 1.3 % of the default's or better.  After
this study, in scratch under its rule: one scaled mean move centred on the running mean (one
more row of [15] in place of ``delta``) kept ``rnn-delayed``'s draws (0.55 below 0.05) but took
the sines to 0.00601 and 0.0108 and the heating tank only to 0.506: not admissible.

The variable: the scaled moves off (the default then, ``scaled_weight`` 0) or on at weight 1
(studies/control_tasks/scaled_weight_seeds.md later chose 0.1).  The tasks are those of the two
textbook plants where ``for_plant`` gives ``future_moves``, the fopdt and the non-minimum-phase
plant, of :mod:`studies.control_tasks.reference_trajectory` (set-point steps on reference seeds
11 and 12, the sine and, on the non-minimum-phase plant only, the input load: the fopdt's load
is a test task), over seeds 1000-1009; the long-horizon checks of the other studies (the
linear oscillator at ``delay`` 20, draws 1000-1059; ``rnn-delayed`` at ``delta`` 55, draws
1000-1019); and the heating tank's index at 50 000 ticks (seeds 1000-1009).

The rule, written before this study's run: the scaled moves are admissible when none of their
runs fails, each task's median is within
:data:`~studies.control_tasks.integral_action.TASK_MARGIN` of the default's, the median
recovery time after the non-minimum-phase load is at most ``TASK_MARGIN`` times the default's
and each check's share below its threshold is at least the default's; they are chosen when
admissible and their median heating-tank index is at most
:data:`~studies.control_tasks.delayed_tau.GAIN` of the default's.  Run from the repository's
root::

    python -m studies.control_tasks.scaled_moves \\
        --out studies/control_tasks/scaled_moves.md --jobs 2

Examples
--------
>>> FORMS, [k for p, k in CASES if p == "non-minimum-phase"]
((False, True), ['steps-11', 'steps-12', 'sine', 'load'])
"""

from __future__ import annotations

from studies.command import run_study
from studies.control_tasks import sweep
from studies.control_tasks.delayed_tau import CASES, GAIN, SEEDS, TANK_SEEDS
from studies.control_tasks.integral_action import TASK_MARGIN
from studies.control_tasks.mu_perception import arguments
from studies.control_tasks.output_offset import CHECKS, ParameterRuns

#: The scaled moves off (the default then, the baseline) and on at weight 1.
FORMS = (False, True)
RUNS = ParameterRuns("scaled_weight", ((False, 0.0), (True, 1.0)))


def admissible(results: dict) -> bool:
    """The rule's conditions for the scaled moves against the default
    (:func:`~studies.control_tasks.sweep.kept`)."""
    return sweep.kept(results, True, False, CASES, CHECKS, TASK_MARGIN)


def choose(results: dict) -> bool:
    """The module's rule: the scaled moves if admissible and their median heating-tank index
    is at most ``GAIN`` of the default's."""
    return admissible(results) and (sweep.tank_index(results, True)
                                    <= GAIN * sweep.tank_index(results, False))


def rows(results: dict) -> list[str]:
    """The table: per task both forms' medians, the recovery, the checks, the heating tank and
    the verdict."""
    return sweep.table(results, FORMS, ["default", "scaled moves"], cases=CASES, checks=CHECKS,
                       tank_seeds=TANK_SEEDS,
                       verdict="admissible (no failure, each task and the recovery within "
                               f"{TASK_MARGIN} of the default's, the checks' shares kept)",
                       admissible=lambda _: admissible(results))


def report(args) -> str:
    """The study's Markdown: the medians, the verdict."""
    results = sweep.measure(FORMS, args.jobs, run=RUNS.run, cases=CASES, seeds=SEEDS,
                            check=RUNS.check, checks=CHECKS, tank=RUNS.tank,
                            tank_seeds=TANK_SEEDS)
    return sweep.page("[15] reading the moves scaled by where the action stood",
                      "scaled_moves", rows(results),
                      f"the scaled moves {'on' if choose(results) else 'off'}", SEEDS)


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
