"""Algorithm 3's reservoir time constant ``tau`` beyond the short horizon, on TUNING seeds,
tasks and draws only.

Algorithm 3 runs at ``tau`` 0.1 where its ``delay`` is above the short horizon (10 ticks), and
at Algorithm 2's 0.15 at or below it (``studies/control_tasks/line8_gains.md``).  Three
earlier measures point the other way beyond the short horizon:

- ``studies/control_tasks/future_moves.md``: ``tau`` 0.2 took the fopdt steps from 0.0193 to
  0.0134, the non-minimum-phase steps from 0.0552 to 0.0452 and the heating tank from 0.515
  to 0.497, but the linear oscillator at ``delay`` 20 diverged (median 740);
- ``studies/control_tasks/heating_tank_memory.md``: ``tau`` 0.15 with ``lambda_f`` 0.999
  read 0.508 against 0.522 without it (before ``future_moves``);
- a probe in scratch before this study (``tau`` 0.15, the heating tank's seeds 1000-1004):
  0.491 against 0.515.  An earlier session also saw ``tau`` 0.2 on the heating tank's test
  seeds (0.493, the row ``idrnn-tau-0.2`` of ``comparisons/heating-tank``); no other value was
  ever run there.

``studies/control_tasks/heating_tank_error.md`` shows where the heating tank's index lies: the
rise is at the plant's limit (as NEPSAC's, on the plant's equations), but the IDRNN lets go of
the full flow early in the fall and wobbles in the holds and ramps.

The variable: ``tau`` where Algorithm 3 runs beyond the short horizon, 0.1 (the default) to
0.175.  The tasks are those of the two textbook plants where ``for_plant`` runs Algorithm 3
beyond the short horizon, the fopdt and the non-minimum-phase plant, of
:mod:`studies.control_tasks.reference_trajectory` (set-point steps on reference seeds 11 and 12,
the sine and, on the non-minimum-phase plant only, the input load: the fopdt's load is a test
task), over seeds 1000-1009; the long-horizon checks of the other studies (the linear
oscillator at ``delay`` 20, draws 1000-1059; ``rnn-delayed`` at ``delta`` 55, draws
1000-1019); and the heating tank's index at 50 000 ticks (seeds 1000-1009).

The rule, written before this study's run: a ``tau`` is admissible when none of its runs
fails, each task's median is within :data:`~studies.control_tasks.integral_action.TASK_MARGIN`
of 0.1's, and each check's share below its threshold is at least 0.1's; the chosen ``tau`` is
the admissible one of the lowest median heating-tank index, if at most :data:`GAIN` of 0.1's;
else 0.1.  Run from the repository's root::

    python -m studies.control_tasks.delayed_tau \\
        --out studies/control_tasks/delayed_tau.md --jobs 2

Examples
--------
>>> TAUS[0], [k for p, k in CASES if p == "non-minimum-phase"]
(0.1, ['steps-11', 'steps-12', 'sine', 'load'])
"""

from __future__ import annotations

from studies.command import run_study
from studies.control_tasks import sweep
from studies.control_tasks.future_moves import heating_tank
from studies.control_tasks.integral_action import TASK_MARGIN
from studies.control_tasks.mu_perception import arguments
from studies.control_tasks.output_offset import CASES, CHECKS, SEEDS, check_error
from studies.control_tasks.reference_trajectory import run_error

#: The values of ``tau`` beyond the short horizon, the default first (the baseline).
TAUS = (0.1, 0.125, 0.15, 0.175)
#: The heating tank's seeds.
TANK_SEEDS = tuple(range(1000, 1010))
#: A ``tau`` is chosen only if its median heating-tank index is at most this share of 0.1's.
GAIN = 0.98


def run(args: tuple) -> float:
    """The error of the registry's ``idrnn`` with ``tau`` on ``(tau, plant, kind, seed)``."""
    tau, plant_name, kind, seed = args
    return run_error(plant_name, kind, seed, params={"tau": tau})


def check(args: tuple) -> float:
    """The error of a check's draw with ``tau`` (``(tau, check index, draw)``)."""
    tau, index, draw = args
    return check_error(index, draw, {"tau": tau})


def tank(args: tuple) -> float:
    """The heating tank's index at 50 000 ticks with ``tau`` on a seed."""
    tau, seed = args
    return heating_tank({"tau": tau}, seed)


def admissible(results: dict, tau: float) -> bool:
    """The rule's conditions: no failed run, each task within ``TASK_MARGIN`` of 0.1's median,
    each check's share at least 0.1's."""
    base = TAUS[0]
    return (sweep.finite(results, tau, CASES)
            and all(sweep.median(results, tau, p, k)
                    <= TASK_MARGIN * sweep.median(results, base, p, k) for p, k in CASES)
            and all(sweep.share(results, tau, i, CHECKS) >= sweep.share(results, base, i, CHECKS)
                    for i in range(len(CHECKS))))


def choose(results: dict) -> float:
    """The module's rule: the admissible ``tau`` of the lowest median heating-tank index, if at
    most ``GAIN`` of 0.1's; else 0.1."""
    return sweep.lowest_tank(results, TAUS, admissible, GAIN)


def rows(results: dict) -> list[str]:
    """The tables: per task the median of each ``tau``, the checks, the heating tank and the
    verdicts."""
    return (sweep.header([f"tau {t:g}" for t in TAUS])
            + sweep.task_rows(results, TAUS, CASES) + sweep.check_rows(results, TAUS, CHECKS)
            + [sweep.tank_row(results, TAUS, "median index at 50 000 ticks (degC, seeds "
                                             f"{TANK_SEEDS[0]}-{TANK_SEEDS[-1]})"),
               sweep.verdict_row(f"admissible (no failure, each task within {TASK_MARGIN} of "
                                 "tau 0.1's, the checks' shares kept)", TAUS,
                                 lambda t: admissible(results, t))])


def report(args) -> str:
    """The study's Markdown: the medians, the checks, the verdict."""
    results = sweep.measure(TAUS, args.jobs, run=run, cases=CASES, seeds=SEEDS, check=check,
                            checks=CHECKS, tank=tank, tank_seeds=TANK_SEEDS)
    return sweep.page("Algorithm 3's tau beyond the short horizon", "delayed_tau",
                      rows(results), f"tau {choose(results):g}", SEEDS)


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
