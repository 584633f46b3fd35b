"""Algorithm 3's innovation (``future_innovation``) by horizon, on TUNING seeds and draws only.

Algorithm 2's line 8 aims at ``r - beta (y[k] - yhat[k])``, the model's error fed back as in
internal-model control (``innovation``); Algorithm 3's aims at ``r`` alone, so a bias of its
future read-out stays as an offset and a load is answered only as fast as the read-outs
re-learn.  The error of the prediction that Algorithm 3 inverts is known one horizon late:
``y[k]`` against the future read-out of the activity of ``delay`` ticks before (dynamic matrix
control's output disturbance, read over the horizon;
:func:`ideomotor_ctrl.controllers.idrnn.steps.horizon_error`).  A prototype on the tuning
tasks of :mod:`studies.control_tasks.reference_trajectory` came first (scratch): at a horizon of
5 ticks (the second-order and the integrating plant) ``beta`` 0.5 lowered the set points, the
sine and the load; at 15 and 18 (fopdt, non-minimum phase) the set points rose to 0.2-1.2, an
error fed back a whole horizon late.  So the candidates are rules by horizon, the bound
:data:`~ideomotor_ctrl.controllers.idrnn.defaults.SHORT_HORIZON` of
:mod:`studies.control_tasks.short_horizon`, and ``beta`` 0.5 at every horizon beside them.

The rule, :mod:`studies.control_tasks.mu_perception`'s, applied unchanged: the lowest
geometric mean over its twelve control tasks of the median error over the default's, at most
0.95, with :func:`studies.control_tasks.mu_with_goal.admissible`'s conditions; beside it the
long-horizon checks of :mod:`studies.control_tasks.short_horizon` (the linear oscillator at
``delay`` 20, Algorithm 3 with ``delta`` 55 on ``rnn-delayed``).

Added after the first run of this study, which chose 1 at short horizons (score 0.89 against
0.5's 0.92), because the prototype had measured ``beta`` 1 tripling the second-order plant's
load error on five seeds: a check on the short-horizon plants' tasks of
:mod:`studies.control_tasks.reference_trajectory` (set points, the sine, the load; seeds
1000-1004, tuning only), and the condition that a variant's median there stay within
:data:`CHECK_MARGIN` of the default's on every task; the rule chooses among the variants that
meet it.  Run from the repository's root::

    python -m studies.control_tasks.future_innovation \
        --out studies/control_tasks/future_innovation.md

Examples
--------
>>> params("0.5 at short horizons", 5), params("0.5 at short horizons", 18)
({'future_innovation': 0.5}, {'future_innovation': 0.0})
"""

from __future__ import annotations

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn.defaults import SHORT_HORIZON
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
from studies.control_tasks.reference_trajectory import SEEDS, kinds, run_error

#: Each variant's ``future_innovation`` at (short, long) horizons; ``"default"``: the default
#: before this study, pinned so that the study reruns as it ran.
VARIANTS = {"default": (0.0, 0.0), "0.5 at short horizons": (0.5, 0.0),
            "1 at short horizons": (1.0, 0.0), "0.5 at every horizon": (0.5, 0.5)}
#: The plants ``for_plant`` runs at a short horizon, and the most a variant's median may be on
#: any of their checked tasks, over the default's.
SHORT_PLANTS, CHECK_MARGIN = ("second-order", "integrator-lag"), 1.5


def params(label: str, delay: int) -> dict:
    """Variant ``label``'s parameters for Algorithm 3 with ``delay``."""
    short, long = VARIANTS[label]
    return {"future_innovation": short if delay <= SHORT_HORIZON else long}


def _rule(label: str, resolved: dict) -> dict:
    return params(label, resolved["delay"]) if resolved["delay"] else {}


def _measure(label: str) -> dict[str, list[float]]:
    return measure(ByPlant(_rule, label))


def _oscillator(label: str) -> list[float]:
    return oscillator_errors(ByPlant(_rule, label, delay=20, lambda_f=0.995))


def _delayed(label: str) -> list[float]:
    return delayed_errors(ByPlant(_rule, label, delay=55, dead_time=0))


def _short_check(label: str) -> dict[str, float]:
    """Each short-horizon plant's task median (over the seeds) with variant ``label``."""
    out = {}
    for p in SHORT_PLANTS:
        extra = params(label, ic.IDRNN.resolve({}, plant=ic.plants.make(p))["delay"])
        for k in kinds(p):
            out[f"{p} {k}"] = float(np.median([run_error(p, k, s, params=extra)
                                               for s in SEEDS]))
    return out


def keeps_the_check(check: dict[str, dict[str, float]], label: str) -> bool:
    """Whether ``label``'s medians stay within :data:`CHECK_MARGIN` of the default's.

    Examples
    --------
    >>> keeps_the_check({"default": {"t": 1.0}, "x": {"t": 1.6}}, "x")
    False
    """
    return all(v <= CHECK_MARGIN * check["default"][t] for t, v in check[label].items())


def report(args) -> str:
    """The study's Markdown: each task's median per variant, the score and the verdict, and
    the two long-horizon checks."""
    results, oscillator, delayed, check = by_variant(args.jobs, VARIANTS, list(VARIANTS),
                                                     _measure, _oscillator, _delayed,
                                                     _short_check)
    kept = {label: results[label] for label in VARIANTS if keeps_the_check(check, label)}
    tasks = list(check["default"])
    check_table = ["| short-horizon check (seeds 1000-1004) | " + " | ".join(VARIANTS) + " |",
                   "|---|" + "---|" * len(VARIANTS)]
    check_table += [f"| {t} | " + " | ".join(f"{check[v][t]:.3g}" for v in VARIANTS) + " |"
                    for t in tasks]
    check_table.append("| within the margin | " + " | ".join(
        "yes" if v in kept else "no" for v in VARIANTS) + " |")
    return ("Algorithm 3's innovation by horizon, TUNING seeds and draws only.\n"
            "Made by `python -m studies.control_tasks.future_innovation`.  Medians over seeds "
            "1000-1002 (the random regimes: draws 1000-1059, with the share below 0.01; the "
            "paper's figures 0.0006 / 0.0046 / 0.0017).  A `delay` of at most "
            f"{SHORT_HORIZON} is short.  The rule: that of `mu_perception.py` (chosen only at "
            f"a score of at most {MARGIN}).\n\n"
            + "\n".join(rows(results)) + "\n\n" + "\n".join(check_table)
            + f"\n\nBy the rule, among the variants within the check's margin of "
            f"{CHECK_MARGIN}: {choose(kept)}.\n\n"
            + "\n".join(long_horizon_rows(oscillator, delayed)) + "\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
