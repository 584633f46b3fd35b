"""The memory of Algorithm 3's future read-out (``lambda_f``) at long horizons, on TUNING seeds
and tasks only.

On the heating tank a future read-out that forgets more slowly lowers the index
(``studies/control_tasks/heating_tank_memory.md``: ``lambda_f`` 0.999 against the default's
0.99).  The textbook plants where ``for_plant`` runs Algorithm 3 at a long horizon (``delay``
above :data:`~ideomotor_ctrl.controllers.idrnn.defaults.SHORT_HORIZON`: the fopdt and the
non-minimum-phase plants) run the tuning tasks of
:mod:`studies.control_tasks.reference_trajectory` (set points, a sine and, where it is a
tuning task, a load; seeds 1000-1004) with the same values.  A scratch run of ``lambda_f``
0.995 on these tasks came first.  The rule, :mod:`studies.control_tasks.mu_perception`'s: a
value becomes the default at long horizons only if its geometric mean over these tasks of its
median over the default's is at most 0.95.  Run from the repository's root::

    python -m studies.control_tasks.future_memory --out studies/control_tasks/future_memory.md

Examples
--------
>>> VALUES, PLANTS
((0.99, 0.995, 0.999), ('fopdt', 'non-minimum-phase'))
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

import numpy as np

from studies.command import run_study
from studies.control_tasks.mu_perception import MARGIN, arguments
from studies.control_tasks.reference_trajectory import SEEDS, kinds, run_error

PLANTS = ("fopdt", "non-minimum-phase")
#: ``lambda_f``: the default's (``lambda_p``, 0.99) first.
VALUES = (0.99, 0.995, 0.999)


def _error(case: tuple) -> float:
    plant_name, kind, seed, value = case
    return run_error(plant_name, kind, seed, params={"lambda_f": value})


def measure(jobs: int) -> dict[tuple, float]:
    """Each (plant, kind, value)'s median over the seeds."""
    cases = [(p, k, s, v) for p in PLANTS for k in kinds(p) for s in SEEDS for v in VALUES]
    with ProcessPoolExecutor(jobs) as pool:
        errors = list(pool.map(_error, cases, chunksize=4))
    out: dict[tuple, list[float]] = {}
    for (p, k, _, v), e in zip(cases, errors, strict=True):
        out.setdefault((p, k, v), []).append(e)
    return {key: float(np.median(e)) for key, e in out.items()}


def score(medians: dict[tuple, float], value: float) -> float:
    """The geometric mean over every plant's tasks of ``value``'s median over the default's."""
    return float(np.exp(np.mean([np.log(medians[p, k, value] / medians[p, k, VALUES[0]])
                                 for p in PLANTS for k in kinds(p)])))


def choose(medians: dict[tuple, float]) -> float:
    """The module's rule: the value of the lowest score if at most
    :data:`~studies.control_tasks.mu_perception.MARGIN`, else the default's.

    Examples
    --------
    >>> from studies.control_tasks.reference_trajectory import kinds
    >>> m = {(p, k, v): 1.0 for p in PLANTS for k in kinds(p) for v in VALUES}
    >>> choose(m), choose(m | {(p, k, 0.999): 0.5 for p in PLANTS for k in kinds(p)})
    (0.99, 0.999)
    """
    best, best_score = VALUES[0], MARGIN
    for value in VALUES[1:]:
        if (s := score(medians, value)) <= best_score:
            best, best_score = value, s
    return best


def report(args) -> str:
    """The study's Markdown: the medians, the scores and the verdict."""
    m = measure(args.jobs)
    head = " | ".join(f"lambda_f {v:g}" for v in VALUES)
    lines = [f"| plant | task | {head} |", "|---|---|" + "---|" * len(VALUES)]
    lines += [f"| {p} | {k} | " + " | ".join(f"{m[p, k, v]:.3g}" for v in VALUES) + " |"
              for p in PLANTS for k in kinds(p)]
    scores = ", ".join(f"lambda_f {v:g}: {score(m, v):.3g}" for v in VALUES[1:])
    return ("The future read-out's memory at long horizons, TUNING seeds and tasks only.\n"
            "Made by `python -m studies.control_tasks.future_memory`.  Medians over seeds "
            "1000-1004 of the mean absolute error (the tasks of "
            "`studies/control_tasks/reference_trajectory.md`).  The rule: the module "
            f"docstring (a score of at most {MARGIN}).\n\n" + "\n".join(lines)
            + f"\n\nScores (geometric mean of the median over lambda_f 0.99's): {scores}.\n\n"
            f"By the rule: lambda_f {choose(m):g}.\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
