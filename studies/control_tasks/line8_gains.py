"""Line 8's two gains by algorithm: ``tau`` in Algorithm 3 and ``innovation`` in Algorithm 2, on
TUNING seeds and draws only.

Line 8 aims the prediction at ``r`` a share ``tau`` of the way a tick (equation 8; Algorithm 3
at ``tau`` 0.1, Algorithm 2 at 0.15), and Algorithm 2's line 8 at ``r - beta (y - yhat)`` with
``beta = innovation`` 0.5 (docs/idrnn-defaults.md).  After a load both set how fast the loop
takes the error back: at ``tau`` 0.1 the second-order plant's error decays by a tenth a tick
once the prediction shows it, and at ``beta`` 0.5 half of the perception's offset stays
uncorrected at each of Algorithm 2's targets.  Prototype sweeps on these tasks (run before
this study was written, which is why it asks only these questions) showed ``tau`` 0.15 in
Algorithm 3 (Algorithm 2's value, so that one ``tau`` serves both) and ``innovation`` 1 in
Algorithm 2 lowering the loads' errors.

The candidates are scoped by the algorithm each plant runs by default: ``tau`` to Algorithm 3
(``delay > 0``), ``innovation`` to Algorithm 2 without a dead time (the dead-time form and
Algorithm 3 keep theirs).  The rule is that of :mod:`studies.control_tasks.mu_perception` (the
lowest geometric mean over its twelve control tasks of the median error over the default's,
at most 0.95, with :func:`studies.control_tasks.mu_with_goal.admissible`'s conditions),
applied unchanged.  Beside it, the check on the paper's own Algorithm 3 plant of
:mod:`studies.control_tasks.short_horizon`: the linear oscillator (``delay`` 20, ``lambda_f``
0.995) on tuning draws 1000-1059.

The study's first run had the first four variants, and by the rule chose ``"both"``; its
check showed ``tau`` 0.15 doubling the linear oscillator's median (0.0033 to 0.00677, 0.93 to
0.88 below 0.01), and the issue asks to keep what the paper's tasks reach.  Written after that
run, and applied to every variant: a variant is chosen only if the linear oscillator's median
stays within 10 % of the default's (:func:`keeps_the_paper`).  The fifth variant, added then,
scopes ``tau`` 0.15 to the short horizons of :mod:`studies.control_tasks.short_horizon`
(``delay`` at most 10), where the first run's long-horizon tasks (first order plus dead time,
non-minimum phase) had shown it flat or worse.  Run from the repository's root::

    python -m studies.control_tasks.line8_gains --out studies/control_tasks/line8_gains.md

Examples
--------
>>> params("both", "delayed", 18), params("both", "instantaneous", 0)
({'tau': 0.15}, {'innovation': 1.0})
>>> params("both, tau at short horizons", "delayed", 18)
{'tau': 0.1}
"""

from __future__ import annotations

import numpy as np

from studies.command import run_study
from studies.control_tasks.goal_read_out import (
    ByPlant,
    by_variant,
    check_rows,
    measure,
    oscillator_errors,
)
from studies.control_tasks.mu_perception import MARGIN, arguments, choose, rows
from studies.control_tasks.short_horizon import SHORT_HORIZON

_TAU, _INNOVATION = {"tau": 0.15}, {"innovation": 1.0}
#: Each variant's parameters by algorithm (``IDRNNConfig.algorithm``); ``"default"``: the
#: default before this study, pinned so that the study reruns as it ran.
VARIANTS = {"default": {"delayed": {"tau": 0.1}, "instantaneous": {"innovation": 0.5}},
            "tau 0.15 in Algorithm 3": {"delayed": _TAU, "instantaneous": {"innovation": 0.5}},
            "innovation 1 in Algorithm 2": {"delayed": {"tau": 0.1},
                                            "instantaneous": _INNOVATION},
            "both": {"delayed": _TAU, "instantaneous": _INNOVATION},
            "both, tau at short horizons": {"delayed": _TAU, "instantaneous": _INNOVATION,
                                            "long": {"tau": 0.1}}}
#: The most the linear oscillator's median may rise over the default's, for a variant chosen.
PAPER_MARGIN = 1.1


def params(label: str, algorithm: str, delay: int) -> dict:
    """Variant ``label``'s parameters for ``algorithm`` with ``delay`` (none for the dead-time
    form); ``"long"``: its parameters of Algorithm 3 beyond :data:`SHORT_HORIZON`."""
    variant = VARIANTS[label]
    if algorithm == "delayed" and delay > SHORT_HORIZON and "long" in variant:
        return dict(variant["long"])
    return dict(variant.get(algorithm, {}))


def keeps_the_paper(oscillator: dict[str, list[float]], label: str) -> bool:
    """Whether ``label``'s linear-oscillator median is within :data:`PAPER_MARGIN` of the
    default's."""
    return np.median(oscillator[label]) <= PAPER_MARGIN * np.median(oscillator["default"])


def _rule(label: str, resolved: dict) -> dict:
    algorithm = ("delayed" if resolved["delay"] else
                 "dead-time" if resolved["dead_time"] else "instantaneous")
    return params(label, algorithm, resolved["delay"])


def _measure(label: str) -> dict[str, list[float]]:
    return measure(ByPlant(_rule, label))


def _oscillator(label: str) -> list[float]:
    """The linear oscillator's errors (``goal_read_out.oscillator_errors``), Algorithm 3 as
    the paper runs it (``delay`` 20, ``lambda_f`` 0.995)."""
    return oscillator_errors(ByPlant(_rule, label, delay=20, lambda_f=0.995))


def report(args) -> str:
    """The study's Markdown: each task's median per variant, the score and the verdict, and
    the linear oscillator's check."""
    results, oscillator = by_variant(args.jobs, VARIANTS, list(VARIANTS), _measure,
                                     _oscillator)
    check = check_rows("linear oscillator, delay 20 (draws 1000-1059)", 0.01, oscillator)
    kept = {label: results[label] for label in VARIANTS if keeps_the_paper(oscillator, label)}
    return ("Line 8's gains by algorithm, TUNING seeds and draws only.\n"
            "Made by `python -m studies.control_tasks.line8_gains`.  Medians over seeds "
            "1000-1002 (the random regimes: draws 1000-1059, with the share below 0.01; the "
            "paper's figures 0.0006 / 0.0046 / 0.0017).  The rule: that of `mu_perception.py` "
            f"(chosen only at a score of at most {MARGIN}), among the variants that keep the "
            f"linear oscillator's median within {PAPER_MARGIN} of the default's (the table "
            "below; the module docstring says when this condition was added).\n\n"
            + "\n".join(rows(results)) + "\n\n" + "\n".join(check)
            + f"\n\nKeep the linear oscillator: {', '.join(kept)}.  By the rule: "
            f"{choose(kept)}.\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
