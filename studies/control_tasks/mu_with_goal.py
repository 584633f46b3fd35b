"""The regulariser ``mu_a`` (Algorithm 1, line 1) again, now that the default reads the goal
(``motor_from_goal``), on TUNING seeds and draws only.

At a set-point edge the default's perception predicts the lag to 1e-3 and line 8's targets are
sound, yet the action read from the new activity swings between its limits: with
``lambda_a = 0.9`` line 9 fits about ten samples with ``n_r + n_y + 1`` weights, ``P_a`` sits at
its trace bound, and the read-out generalises from the last activity to the next one by
weights the loop never excited.  Line 1 bounds ``P_a``'s eigenvalues near ``(1 - lambda) /
mu`` (it does not pull the weights to zero: Algorithm 1 as printed omits that term).
:mod:`studies.control_tasks.regularizer` rejected ``mu_a`` before the goal read-out by a rule
that kept the random networks' medians within 1.5 times the default's.

The rule of this study, written before any of its runs: among the variants, the lowest
geometric mean over the eight rule tasks (the seven of :mod:`studies.control_tasks.scan` and
the first-order-lag load) of its median error over the default's, provided that on each random
regime (tuning draws 1000-1059) its median stays below the paper's figure for that regime
(:data:`PAPER`: what the default's medians beat today) and its share below 0.01 is at most
0.05 lower than the default's, and that it fails no tuning task the default does not fail
(:func:`studies.control_tasks.goal_read_out.fails`); else the default.  Run from the
repository's root::

    python -m studies.control_tasks.mu_with_goal --out studies/control_tasks/mu_with_goal.md

Examples
--------
>>> VARIANTS["default"], PAPER["rnn-converging"]
({}, 0.0006)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

import ideomotor_ctrl as ic
from studies.command import run_study
from studies.control_tasks import goal_read_out
from studies.control_tasks.goal_read_out import fails, measure, task_rows
from studies.control_tasks.regularizer import REGIMES

VARIANTS = {"default": {}, "mu_a 1e-6": {"mu_a": 1e-6}, "mu_a 1e-4": {"mu_a": 1e-4},
            "mu_a 1e-3": {"mu_a": 1e-3}, "mu_a 1e-2": {"mu_a": 1e-2}}
#: The paper's figures (its Figs. 2-4) for the random regimes, as comparisons/random-networks
#: shows them.
PAPER = {"rnn-converging": 0.0006, "rnn-oscillatory": 0.0046, "rnn-diverging": 0.0017}


def idrnn_with(params: dict) -> Callable:
    """The registry's ``idrnn`` for a plant and a seed, given ``params``."""
    return lambda plant, seed: ic.controllers.make("idrnn", seed=seed, plant=plant, **params)


def score(results: dict, label: str) -> float:
    """The geometric mean over the rule tasks (``goal_read_out.RULE_TASKS``) of ``label``'s
    median over the default's."""
    return goal_read_out.score(results, label, "default")


def admissible(results: dict, label: str) -> bool:
    """The rule's conditions on the random regimes and on failures."""
    r, base = results[label], results["default"]
    for g in REGIMES:
        share, base_share = np.mean(np.array(r[g]) < 0.01), np.mean(np.array(base[g]) < 0.01)
        if not (np.median(r[g]) < PAPER[g] and share >= base_share - 0.05):
            return False
    return not any(fails(r[t], t) and not fails(base[t], t) for t in r if t not in REGIMES)


def choose(results: dict) -> str:
    """The module's rule on ``{variant: measure(...)}``.

    Examples
    --------
    >>> from studies.control_tasks.goal_read_out import RULE_TASKS
    >>> base = {t: [1.0] for t in RULE_TASKS} | {g: [1e-6] for g in REGIMES}
    >>> better = {t: [0.5] for t in RULE_TASKS} | {g: [1e-3] for g in REGIMES}
    >>> choose({"default": base, "x": better})
    'default'
    >>> choose({"default": base, "x": better | {g: [1e-4] for g in REGIMES}})
    'x'
    """
    best, best_score = "default", 1.0
    for label in results:
        if label != "default" and admissible(results, label):
            s = score(results, label)
            if s < best_score:
                best, best_score = label, s
    return best


def score_rows(results: dict[str, dict[str, list[float]]], score_of: Callable,
               tasks: str) -> list[str]:
    """The table: each task's median per variant (``task_rows``), then each variant's score
    ``score_of(results, label)`` over ``tasks`` (their name in the row) and whether it is
    :func:`admissible`."""
    rows = task_rows(results)
    rows.append(f"| geometric mean over {tasks}, against the default | "
                + " | ".join(f"{score_of(results, label):.2f}" for label in results) + " |")
    rows.append("| admissible (regimes below the paper's figures, shares, no new failure) | "
                + " | ".join("yes" if label == "default" or admissible(results, label)
                             else "no" for label in results) + " |")
    return rows


def report(args) -> str:
    """The study's Markdown: each task's median per variant, the scores and the verdict."""
    results = {label: measure(idrnn_with(params)) for label, params in VARIANTS.items()}
    rows = score_rows(results, score, "the eight rule tasks")
    return ("The regulariser mu_a with the goal read-out, TUNING seeds and draws only.\n"
            "Made by `python -m studies.control_tasks.mu_with_goal`.  Medians over seeds "
            "1000-1002 (the random regimes: draws 1000-1059, with the share below 0.01; the "
            "paper's figures 0.0006 / 0.0046 / 0.0017).  The rule: the module docstring.\n\n"
            + "\n".join(rows) + f"\n\nBy the rule: {choose(results)}.\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv)


if __name__ == "__main__":
    main()
