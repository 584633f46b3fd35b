"""The perception's regulariser ``mu_p`` (Algorithm 1, line 1 of lines 13 [14]), on TUNING seeds
and draws only.

During a calm hold (a set point kept for hundreds of ticks) the reservoir is barely excited and,
with ``lambda_p = 0.99`` and the default's ``mu_p = 1e-10``, ``P_p`` grows by ``1 / lambda_p``
a tick in every direction the hold does not excite (``0.99^-500`` is about 150).  A load at
the plant's input then meets a wound-up ``P_p``: line 13 moves ``W_pr`` far in directions the
loop never taught, the perception's next predictions overshoot the output several times over
(seen on the first-order lag's load), and line 8's targets and the actions swing between the
limits.  Line 1 bounds ``P_p``'s eigenvalues near ``(1 - lambda_p) / mu_p``.

The rule of this study, written before any of its runs: among the variants, the lowest
geometric mean over the twelve control tasks (the seven of :mod:`studies.control_tasks.scan`
and the five loads of :mod:`studies.control_tasks.goal_read_out`) of its median error over the
default's, provided that it is at most 0.95 (a gain beyond the seeds' noise), that the
conditions of :func:`studies.control_tasks.mu_with_goal.admissible` hold (each random
regime's median below the paper's figure, its share below 0.01 at most 0.05 under the
default's, no new failure); else the default.  Run from the repository's root::

    python -m studies.control_tasks.mu_perception --out studies/control_tasks/mu_perception.md

Examples
--------
>>> VARIANTS["default"], len(TASKS)
({}, 12)
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

import numpy as np

from studies.command import run_study
from studies.control_tasks.goal_read_out import LOADS, measure
from studies.control_tasks.mu_with_goal import admissible, idrnn_with, score_rows
from studies.control_tasks.scan import TASKS as SCAN_TASKS

VARIANTS = {"default": {}, "mu_p 1e-9": {"mu_p": 1e-9}, "mu_p 1e-8": {"mu_p": 1e-8},
            "mu_p 1e-7": {"mu_p": 1e-7}, "mu_p 1e-6": {"mu_p": 1e-6}}
#: The tasks of the rule: the scan's seven and the five loads.
TASKS = list(SCAN_TASKS) + [f"{p}-load" for p in LOADS]
#: The most a variant's score may be to be chosen.
MARGIN = 0.95


def score(results: dict, label: str) -> float:
    """The geometric mean over :data:`TASKS` of ``label``'s median over the default's."""
    return float(np.exp(np.mean(np.log([np.median(results[label][t])
                                        / np.median(results["default"][t])
                                        for t in TASKS]))))


def choose(results: dict) -> str:
    """The module's rule on ``{variant: measure(...)}``.

    Examples
    --------
    >>> from studies.control_tasks.regularizer import REGIMES
    >>> base = {t: [1.0] for t in TASKS} | {g: [1e-6] for g in REGIMES}
    >>> choose({"default": base, "x": base | {t: [0.97] for t in TASKS}})
    'default'
    >>> choose({"default": base, "x": base | {t: [0.5] for t in TASKS}})
    'x'
    """
    best, best_score = "default", MARGIN
    for label in results:
        if label != "default" and admissible(results, label):
            s = score(results, label)
            if s <= best_score:
                best, best_score = label, s
    return best


def _measure(params: dict) -> dict[str, list[float]]:
    return measure(idrnn_with(params))


def measure_all(variants: dict[str, dict], jobs: int) -> dict[str, dict[str, list[float]]]:
    """:func:`~studies.control_tasks.goal_read_out.measure` of the registry's ``idrnn`` with
    each variant's parameters, ``jobs`` variants at a time."""
    with ProcessPoolExecutor(jobs) as pool:
        return dict(zip(variants, pool.map(_measure, variants.values()), strict=True))


def rows(results: dict[str, dict[str, list[float]]]) -> list[str]:
    """The table: each task's median per variant, then each variant's score over the twelve
    control tasks and whether it is admissible (``mu_with_goal.score_rows``)."""
    return score_rows(results, score, "the twelve control tasks")


def report(args) -> str:
    """The study's Markdown: each task's median per variant, the scores and the verdict."""
    results = measure_all(VARIANTS, args.jobs)
    return ("The perception's regulariser mu_p, TUNING seeds and draws only.\n"
            "Made by `python -m studies.control_tasks.mu_perception`.  Medians over seeds "
            "1000-1002 (the random regimes: draws 1000-1059, with the share below 0.01; the "
            "paper's figures 0.0006 / 0.0046 / 0.0017).  The rule: the module docstring "
            f"(chosen only at a score of at most {MARGIN}).\n\n"
            + "\n".join(rows(results)) + f"\n\nBy the rule: {choose(results)}.\n")


def arguments(parser) -> None:
    """The study's own option, ``--jobs``."""
    parser.add_argument("--jobs", type=int, default=2, help="processes (default 2)")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
