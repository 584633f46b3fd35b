"""Algorithm 3's future read-out learned as an open-loop predictor (``future_moves``), on
TUNING seeds and draws only.

:mod:`studies.control_tasks.future_read_out` found line 8 of Algorithm 3 blind in a settled
hold at long horizons: the future read-out, fit in closed loop, predicts the set point, for the
loop has always brought the output back there.  A multi-step predictor learned in closed loop
needs the inputs that came after its observation: with ``future_moves`` [15] also reads the
changes of the actions over the horizon
(:func:`ideomotor_ctrl.controllers.idrnn.steps.action_changes`), and line 8 predicts with the
moves the reference drives, learned from the reference's changes, and the others left out
(:mod:`ideomotor_ctrl.controllers.idrnn.move_plan`).  A prototype around the registry's IDRNN
(scratch) came first, on these tasks and seeds: the fopdt and non-minimum-phase steps and the
heating tank better, the non-minimum-phase load worse.  The option's first form held the
action over the whole horizon: it lagged a sine by 6 ticks (the linear oscillator 0.218, no
draw below 0.01) and failed ``rnn-delayed`` at ``delta`` 55 (0.391); its second form
planned the moves the reference drives (the oscillator 0.00173, ``delta`` 55 0.0501, the
non-minimum-phase load still 0.159); its third form also fed back the output disturbance in
holds (``future_innovation`` 1 by default with the option: the fopdt steps 0.0192, the
non-minimum-phase steps 0.0525 and load 0.101, ``delta`` 55 0.0501, a score of 0.95, not
admissible).  A scratch trace of the non-minimum-phase load (tuning seed 1007) then showed the
option's motor gain ``M`` falling from 7.5 to 4.2 within 300 ticks of the load, the loop
shaking ever harder on it: a read-out fit over 100 ticks of closed loop (``lambda_f =
lambda_p`` 0.99) takes the load's offset for the action's effect.  An open-loop predictor may
keep a longer memory than the perception, which must track; but from the start a long memory
also keeps the babbling's excursions (on the page of 759456c ``lambda_f`` 0.999 took that load
to 0.0753 and its recovery from 14.6 to 9.7 s, and the fopdt steps from 0.0192 to 0.0317).
This page is the fourth form's: [15] forgets at ``lambda_p`` through the warm-up and
:data:`~ideomotor_ctrl.controllers.idrnn.move_plan.SHORT_MEMORY_TICKS` ticks after it, then at
``lambda_f``, 0.997 by default with the option (scratch, on these seeds and draws: a switch
after 500 ticks beat ramps of the forgetting factor and a reset of ``P_f`` at the warm-up's
end), run again under the same rule.

Variants, where the registry's IDRNN runs Algorithm 3 beyond
:data:`~ideomotor_ctrl.controllers.idrnn.defaults.SHORT_HORIZON` (the fopdt, the
non-minimum-phase plant, the heating tank and the long-horizon checks): ``future_moves``,
``future_moves`` with ``tau`` 0.2 (line 8 gentler, where the prototype's heating tank did best),
and ``future_moves`` with ``lambda_f`` 0.99 (the third form) and 0.999.  Beside the twelve
control tasks, the drift task and the checks, the heating tank's index at 50 000 ticks (seeds
1000-1004, the heating-tank comparison's ``idrnn-default`` row) and the non-minimum-phase
load's recovery time (:func:`studies.control_tasks.surprise_action.recovery`, seeds
1000-1009), reported, not judged.

The rule, written before this study's run: a variant is admissible when it meets
:func:`studies.control_tasks.mu_with_goal.admissible`'s conditions and keeps every task's
median within :data:`~studies.control_tasks.integral_action.TASK_MARGIN` of the default's (the
checks included); the chosen one is the admissible variant of the lowest geometric mean
(:func:`~studies.control_tasks.integral_action.score`), if at most
:data:`~studies.control_tasks.mu_perception.MARGIN`
(:func:`~studies.control_tasks.integral_action.choose`); the heating tank is reported, not
judged.  Run from the repository's root::

    python -m studies.control_tasks.future_moves \\
        --out studies/control_tasks/future_moves.md --jobs 2

Examples
--------
>>> sorted(VARIANTS)[:3]
['default', 'future_moves', 'future_moves, lambda_f 0.99']
"""

from __future__ import annotations

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.compare.runner import run_task
from ideomotor_ctrl.controllers.idrnn.defaults import SHORT_HORIZON
from studies.command import run_study
from studies.control_tasks.future_read_out import heating_tank_task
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
from studies.control_tasks.integral_action import DRIFT, choose, verdict_rows, with_checks
from studies.control_tasks.mu_perception import arguments
from studies.control_tasks.surprise_action import recovery

#: What each variant gives where the registry's IDRNN runs Algorithm 3 beyond the short horizon.
VARIANTS = {"default": {},
            "future_moves": {"future_moves": True},
            "future_moves, tau 0.2": {"future_moves": True, "tau": 0.2},
            "future_moves, lambda_f 0.99": {"future_moves": True, "lambda_f": 0.99},
            "future_moves, lambda_f 0.999": {"future_moves": True, "lambda_f": 0.999}}
#: The seeds of the non-minimum-phase load's recovery time (reported, not judged).
RECOVERY_SEEDS = tuple(range(1000, 1010))
#: The heating tank's seeds and ticks.
HEATING_TANK_SEEDS = (1000, 1001, 1002, 1003, 1004)
HEATING_TANK_TICKS = 50_000


class Moves:
    """The registry's ``idrnn`` for a plant and a seed with ``given`` and a variant's
    parameters where it runs Algorithm 3 beyond the short horizon."""

    def __init__(self, variant: dict, **given):
        self.variant, self.given = variant, given

    def params(self, plant) -> dict:
        """The parameters the variant gives on ``plant``."""
        delay = ic.IDRNN.resolve(self.given, plant=plant)["delay"]
        return self.given | (self.variant if delay > SHORT_HORIZON else {})

    def __call__(self, plant, seed):
        return ic.controllers.make("idrnn", seed=seed, plant=plant, **self.params(plant))


def _measure(variant: dict) -> dict[str, list[float]]:
    make = Moves(variant)
    out = measure(make)
    out[DRIFT] = [error("first-order-lag", load_reference("first-order-lag"), 3000, s, make,
                        last=500, plant_params={"gain_drift": 0.002}) for s in SEEDS]
    return out


def _oscillator(variant: dict) -> list[float]:
    return oscillator_errors(Moves(variant, delay=20, lambda_f=0.995))


def _delayed(variant: dict) -> list[float]:
    return delayed_errors(Moves(variant, delay=55, dead_time=0))


def heating_tank(variant: dict, seed: int) -> float:
    """The heating tank's index at :data:`HEATING_TANK_TICKS` (degC) of the heating-tank
    comparison's ``idrnn-default`` row with the variant's parameters (its plant runs Algorithm
    3 at ``delay`` 17), on ``seed``."""
    task = heating_tank_task(seed, HEATING_TANK_TICKS, variant, key=f"future-moves-{seed}")
    return float(run_task(task)["meta"]["metrics"]["index_final"])


def _heating_tank(job: tuple[dict, int]) -> float:
    return heating_tank(*job)


def _recovery(job: tuple[dict, int]) -> float:
    variant, seed = job
    return recovery("non-minimum-phase", seed, Moves(variant))


def report(args) -> str:
    """The study's Markdown: each task's median error per variant, the scores, the verdict,
    the long-horizon checks and the heating tank."""
    labels, variants = list(VARIANTS), list(VARIANTS.values())
    errors, oscillator, delayed = by_variant(args.jobs, labels, variants, _measure,
                                             _oscillator, _delayed)
    jobs = [(v, s) for v in variants for s in HEATING_TANK_SEEDS]
    tank = by_variant(args.jobs, [f"{label}|{s}" for label in labels
                                  for s in HEATING_TANK_SEEDS], jobs, _heating_tank)[0]
    jobs = [(v, s) for v in variants for s in RECOVERY_SEEDS]
    recoveries = by_variant(args.jobs, [f"{label}|{s}" for label in labels
                                        for s in RECOVERY_SEEDS], jobs, _recovery)[0]
    judged = with_checks(errors, oscillator, delayed)
    rows = task_rows(errors) + verdict_rows(errors, judged)
    rows.append("| heating tank, median index at 50 000 ticks (degC, seeds 1000-1004; "
                "reported, not judged) | " + " | ".join(
                    f"{np.median([tank[f'{v}|{s}'] for s in HEATING_TANK_SEEDS]):.3g}"
                    for v in labels) + " |")
    rows.append("| non-minimum-phase load, median recovery time to 0.05 (s, seeds 1000-1009; "
                "reported, not judged) | " + " | ".join(
                    f"{np.median([recoveries[f'{v}|{s}'] for s in RECOVERY_SEEDS]):.3g}"
                    for v in labels) + " |")
    return ("Algorithm 3's future read-out learned as an open-loop predictor, TUNING seeds "
            "and draws only.\nMade by `python -m studies.control_tasks.future_moves`.  "
            "Medians over seeds 1000-1002 (the random regimes: draws 1000-1059, with the share "
            "below 0.01).  The rule: the module docstring.\n\n"
            + "\n".join(rows) + "\n\n" + "\n".join(long_horizon_rows(oscillator, delayed))
            + f"\n\nBy the rule: {choose(judged)}.\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
