"""Algorithm 3's future read-out reading the perception (``future_from_perception``), on TUNING
seeds and draws only.

After a load at the input of the second-order plant (Algorithm 3, ``delay`` 5) the one-step
perception follows the output within 0.01, but the future read-out ``W_fr v_r`` keeps
predicting the set point for hundreds of ticks while the output is far from it: Algorithm 3's
reservoir carries the output only through its weak input weights (``kappa`` 0.1), and
``mu_f`` keeps ``W_fr`` from the large weights that would read it back.  Line 8 then sees no
error to correct.  With ``future_from_perception`` the future read-out also reads the
perception that drove the reservoir, ``v_f = W_fr v_r + W_fp v_p`` (docs/learning-variants.rst).

The rule is that of :mod:`studies.control_tasks.mu_perception` (the lowest geometric mean over
its twelve control tasks of the median error over the default's, at most 0.95, with
:func:`studies.control_tasks.mu_with_goal.admissible`'s conditions), applied unchanged; a
prototype sweep of the option (with ``mu_f`` 1e-4 and 1e-2 beside it) had been run on these
tasks before this study was written, which is why the study asks only the one question the
rule was written for, without a new parameter.  Beside the rule, a check on the paper's own
Algorithm 3 plant: the linear oscillator (``delay`` 20, ``lambda_f`` 0.995, as
``comparisons/random-networks.toml``) on tuning draws 1000-1059.  Run from the repository's
root::

    python -m studies.control_tasks.future_perception \
        --out studies/control_tasks/future_perception.md

Examples
--------
>>> VARIANTS["default"], VARIANTS["future from perception"]
({'future_from_perception': False}, {'future_from_perception': True})
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

from studies.command import run_study
from studies.control_tasks.goal_read_out import check_rows, oscillator_errors
from studies.control_tasks.mu_perception import MARGIN, arguments, choose, measure_all, rows
from studies.control_tasks.mu_with_goal import idrnn_with

#: ``"default"``: the default before this study, without (pinned, so the study reruns as run).
VARIANTS = {"default": {"future_from_perception": False},
            "future from perception": {"future_from_perception": True}}


def _oscillator(params: dict) -> list[float]:
    """The linear oscillator's errors (``goal_read_out.oscillator_errors``), Algorithm 3 as
    the paper runs it (``delay`` 20, ``lambda_f`` 0.995)."""
    return oscillator_errors(idrnn_with(params | {"delay": 20, "lambda_f": 0.995}))


def report(args) -> str:
    """The study's Markdown: each task's median per variant, the score and the verdict, and
    the linear oscillator's check."""
    results = measure_all(VARIANTS, args.jobs)
    with ProcessPoolExecutor(args.jobs) as pool:
        oscillator = dict(zip(VARIANTS, pool.map(_oscillator, VARIANTS.values()), strict=True))
    check = check_rows("linear oscillator (draws 1000-1059)", 0.01, oscillator)
    return ("Algorithm 3's future read-out reading the perception, TUNING seeds and draws only.\n"
            "Made by `python -m studies.control_tasks.future_perception`.  Medians over seeds "
            "1000-1002 (the random regimes: draws 1000-1059, with the share below 0.01; the "
            "paper's figures 0.0006 / 0.0046 / 0.0017).  The rule: that of "
            f"`mu_perception.py` (chosen only at a score of at most {MARGIN}).\n\n"
            + "\n".join(rows(results)) + f"\n\nBy the rule: {choose(results)}.\n\n"
            + "\n".join(check) + "\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
