"""Algorithm 3's future read-out at short and long horizons (``future_from_perception`` and
``mu_f`` by ``delay``), on TUNING seeds and draws only.

:mod:`studies.control_tasks.future_perception` made the future read-out read the perception
(``v_f = W_fr v_r + W_fp v_p``) wherever Algorithm 3 runs.  It helped the two plants whose
horizon (the ``delay`` ``for_plant`` derives from the measured response) is 5 ticks, the
second-order and the integrating plant, and hurt the non-minimum-phase plant (``delay`` 18),
its set-point task, and, checked afterwards, Algorithm 3 with ``delta`` 55 on ``rnn-delayed``.
Prototype sweeps on these tasks (run before this study was written, which is why it asks only
these questions) showed the same split for the future read-out's regulariser: ``mu_f`` 1e-4
in place of 1e-3 halves the two short-horizon loads' errors and doubles the non-minimum-phase
load's, with or without the perception.  A longer horizon asks the read-out to predict further
past actions it does not see, so that a freer fit there follows the closed loop's noise.

The candidates are rules by horizon: a ``delay`` of at most :data:`SHORT_HORIZON` is short.
The tuning plants' horizons are 5 (second order, integrator) and 15, 18 (first order plus dead
time, non-minimum phase); any bound from 5 to 14 splits them alike, and 10 is the middle.
The rule is that of :mod:`studies.control_tasks.mu_perception` (the lowest geometric mean over
its twelve control tasks of the median error over the default's, at most 0.95, with
:func:`studies.control_tasks.mu_with_goal.admissible`'s conditions), applied unchanged.
Beside it, two checks with long horizons: the linear oscillator (``delay`` 20, ``lambda_f``
0.995, as ``comparisons/random-networks.toml``) on tuning draws 1000-1059, and Algorithm 3 with
``delta`` 55 on ``rnn-delayed`` (``comparisons/quality.toml``'s row ``idrnn-algorithm-3``) on
tuning draws 1000-1019.  Run from the repository's root::

    python -m studies.control_tasks.short_horizon --out studies/control_tasks/short_horizon.md

Examples
--------
>>> params("short horizons: perception, mu_f 1e-4", 5)
{'future_from_perception': True, 'mu_f': 0.0001}
>>> params("short horizons: perception, mu_f 1e-4", 18)
{'future_from_perception': False, 'mu_f': 0.001}
"""

from __future__ import annotations

from studies.command import run_study
from studies.control_tasks.goal_read_out import (
    ByPlant,
    by_variant,
    delayed_errors,
    long_horizon_rows,
    measure,
    oscillator_errors,
)
from studies.control_tasks.mu_perception import MARGIN, arguments, choose, rows

#: The longest ``delay`` the candidates treat as short.
SHORT_HORIZON = 10
_WITH = {"future_from_perception": True, "mu_f": 1e-3}
_WITHOUT = {"future_from_perception": False, "mu_f": 1e-3}
_FREE = {"future_from_perception": True, "mu_f": 1e-4}
#: Each variant's Algorithm 3 parameters at (short, long) horizons; ``"default"``: the default
#: before this study, pinned so that the study reruns as it ran.
VARIANTS = {"default": (_WITH, _WITH),
            "perception at short horizons": (_WITH, _WITHOUT),
            "mu_f 1e-4 with the perception": (_FREE, _FREE),
            "short horizons: perception, mu_f 1e-4": (_FREE, _WITHOUT)}


def params(label: str, delay: int) -> dict:
    """Variant ``label``'s parameters for Algorithm 3 with ``delay``."""
    short, long = VARIANTS[label]
    return dict(short if delay <= SHORT_HORIZON else long)


def _rule(label: str, resolved: dict) -> dict:
    return params(label, resolved["delay"])


def _measure(label: str) -> dict[str, list[float]]:
    return measure(ByPlant(_rule, label))


def _oscillator(label: str) -> list[float]:
    """The linear oscillator's errors (``goal_read_out.oscillator_errors``), Algorithm 3 as
    the paper runs it (``delay`` 20, ``lambda_f`` 0.995)."""
    return oscillator_errors(ByPlant(_rule, label, delay=20, lambda_f=0.995))


def _delayed(label: str) -> list[float]:
    """``rnn-delayed``'s errors (``goal_read_out.delayed_errors``), Algorithm 3 with
    ``delta`` 55."""
    return delayed_errors(ByPlant(_rule, label, delay=55, dead_time=0))


def report(args) -> str:
    """The study's Markdown: each task's median per variant, the score and the verdict, and
    the two long-horizon checks."""
    results, oscillator, delayed = by_variant(args.jobs, VARIANTS, list(VARIANTS), _measure,
                                              _oscillator, _delayed)
    return ("Algorithm 3's future read-out at short and long horizons, TUNING seeds and draws "
            "only.\nMade by `python -m studies.control_tasks.short_horizon`.  Medians over "
            "seeds 1000-1002 (the random regimes: draws 1000-1059, with the share below 0.01; "
            "the paper's figures 0.0006 / 0.0046 / 0.0017).  A `delay` of at most "
            f"{SHORT_HORIZON} is short.  The rule: that of `mu_perception.py` (chosen only at "
            f"a score of at most {MARGIN}).\n\n"
            + "\n".join(rows(results)) + f"\n\nBy the rule: {choose(results)}.\n\n"
            + "\n".join(long_horizon_rows(oscillator, delayed)) + "\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
