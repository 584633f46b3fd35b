"""The action after a surprise (``surprise_ratio``, ``surprise_ticks``), on TUNING seeds and
draws only.

After a load at the plant's input the default IDRNN answers slowly where a PID answers at once:
on the first-order lag's tuning load (seed 1000) line 8's motor target asks for -0.75 V on the
first tick after the load, the exact need, but the learned read-out moves the action 0.4 V of
the 1 V, and the error leaves the 0.05 band for 0.3 s where the relay-tuned PID's never does.
:mod:`ideomotor_ctrl.controllers.idrnn.surprise` acts on line 8's target itself for a few ticks
when the perception's squared error jumps above ``surprise_ratio`` times its running mean, which
a load does and a set-point change does not.  A prototype around the registry's IDRNN
(scratch) came first, on these tasks and seeds: with the target acted on for 5 ticks after a
jump of 100 times the mean the first-order lag recovered at once, the set-point and tracking
tasks did not move; at Algorithm 3's long horizon (the non-minimum-phase plant) the target
acted on made the load 2.8 times worse.

The rule, written before this study's first run: a variant is admissible when it meets
:func:`studies.control_tasks.mu_with_goal.admissible`'s conditions on the random regimes and on
failures and keeps every task's median error within
:data:`~studies.control_tasks.integral_action.TASK_MARGIN` of the default's (the twelve control
tasks, the drift task and the long-horizon checks); the chosen one is the admissible variant
that brings the most of the five tuning loads' median recovery times within twice the relay
PID's (ties: the lower geometric mean of the errors of
:func:`~studies.control_tasks.integral_action.score`), if it brings more of them within than
the default does.

Its first run (the first five variants) chose the default: every variant failed the margin on
the drift task (2.8e-6 to 4.3e-6 at a ratio of 100, the surprises all in the first ticks after
its two set-point steps, where the action swings far from what the perception has learned on).
The variants with ``surprise_hold`` (a surprise counts only once the reference has held still
that many ticks) were added after that run and before the second, the rule unchanged.  Run from
the repository's root::

    python -m studies.control_tasks.surprise_action \\
        --out studies/control_tasks/surprise_action.md --jobs 2

Examples
--------
>>> sorted(VARIANTS)[:2]
['default', 'ratio 100, 5 ticks, Algorithm 2']
"""

from __future__ import annotations

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl import metrics
from ideomotor_ctrl.seeding import seed_streams
from studies.command import run_study
from studies.control_tasks.goal_read_out import (
    LOADS,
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
from studies.control_tasks.integral_action import (
    DRIFT,
    score,
    verdict_rows,
    with_checks,
    within,
)
from studies.control_tasks.mu_perception import arguments
from studies.control_tasks.mu_with_goal import admissible

#: ``(surprise_ratio, surprise_ticks, algorithms, surprise_hold)`` per variant; ``"2"``: only
#: where the registry's IDRNN runs Algorithm 2 on the plant, ``"2 and 3"``: also Algorithm 3.
VARIANTS = {"default": (0.0, 5, "2", 0),
            "ratio 100, 5 ticks, Algorithm 2": (100.0, 5, "2", 0),
            "ratio 25, 10 ticks, Algorithm 2": (25.0, 10, "2", 0),
            "ratio 400, 5 ticks, Algorithm 2": (400.0, 5, "2", 0),
            "ratio 100, 5 ticks, Algorithms 2 and 3": (100.0, 5, "2 and 3", 0),
            "ratio 100, 5 ticks, Algorithm 2, hold 10": (100.0, 5, "2", 10),
            "ratio 100, 5 ticks, Algorithm 2, hold 50": (100.0, 5, "2", 50)}
#: The plant load's step time (s) and the tick the recovery is counted from.
LOAD_TICK = 2500


class Surprise:
    """The registry's ``idrnn`` for a plant and a seed with ``given`` and a variant's
    ``(ratio, ticks, algorithms, hold)`` where its algorithms include the one the plant runs."""

    def __init__(self, variant: tuple[float, int, str, int], **given):
        self.variant, self.given = variant, given

    def params(self, plant) -> dict:
        """The parameters the variant gives on ``plant``."""
        ratio, ticks, algorithms, hold = self.variant
        resolved = ic.IDRNN.resolve(self.given, plant=plant)
        on = ratio and not resolved["dead_time"] and (algorithms == "2 and 3"
                                                      or not resolved["delay"])
        return self.given | ({"surprise_ratio": ratio, "surprise_ticks": ticks,
                              "surprise_hold": hold} if on else {})

    def __call__(self, plant, seed):
        return ic.controllers.make("idrnn", seed=seed, plant=plant, **self.params(plant))


def recovery(plant_name: str, seed: int, make) -> float:
    """The recovery time (s) to 0.05 after the 1 V load of :data:`LOADS`' task, of the
    controller ``make(plant, controller_seed)`` makes (``inf`` if it did not finish)."""
    ss = seed_streams(seed)
    plant = ic.plants.make(plant_name, seed=ss[0], load=1.0, load_time=250.0)
    ctrl = make(plant, ss[1])
    run = ic.simulate(plant, ctrl, load_reference(plant_name), 3000)
    if not run.finished:
        return float("inf")
    return metrics.recovery_time(run.y, run.r, at=LOAD_TICK, threshold=0.05, dt=plant.dt,
                                 lookahead=getattr(ctrl, "preview", 0))


def _measure(variant) -> dict[str, list[float]]:
    make = Surprise(variant)
    out = measure(make)
    out[DRIFT] = [error("first-order-lag", load_reference("first-order-lag"), 3000, s, make,
                        last=500, plant_params={"gain_drift": 0.002}) for s in SEEDS]
    return out


def _recoveries(variant) -> dict[str, list[float]]:
    make = Surprise(variant)
    return {f"{p}-load": [recovery(p, s, make) for s in SEEDS] for p in LOADS}


def _pid(plant, seed):
    return ic.controllers.make("pid-relay", plant=plant)


def pid_recoveries() -> dict[str, float]:
    """The relay-tuned PID's median recovery time per tuning load."""
    return {f"{p}-load": float(np.median([recovery(p, s, _pid) for s in SEEDS]))
            for p in LOADS}


def _oscillator(variant) -> list[float]:
    return oscillator_errors(Surprise(variant, delay=20, lambda_f=0.995))


def _delayed(variant) -> list[float]:
    return delayed_errors(Surprise(variant, delay=55, dead_time=0))


def recovered(recoveries: dict[str, list[float]], pid: dict[str, float]) -> int:
    """How many loads' median recovery is within twice the PID's.

    Examples
    --------
    >>> recovered({"a-load": [0.0, 0.2, 0.0], "b-load": [3.0]}, {"a-load": 0.0, "b-load": 1.0})
    1
    """
    return sum(float(np.median(v)) <= 2 * pid[t] for t, v in recoveries.items())


def choose(judged: dict, recoveries: dict, pid: dict[str, float], errors: dict) -> str:
    """The module's rule: ``judged`` (errors with the checks), ``recoveries`` per variant,
    the PID's recoveries and ``errors`` (for the score).

    Examples
    --------
    >>> from studies.control_tasks.integral_action import SCORED
    >>> from studies.control_tasks.regularizer import REGIMES
    >>> base = {t: [1.0] for t in SCORED} | {g: [1e-6] for g in REGIMES}
    >>> rec = {"default": {"a-load": [1.0]}, "x": {"a-load": [0.0]}}
    >>> choose({"default": base, "x": base}, rec, {"a-load": 0.0}, {"default": base, "x": base})
    'x'
    """
    best, best_key = "default", (recovered(recoveries["default"], pid), 0.0)
    for label in judged:
        if label == "default" or not (admissible(judged, label) and within(judged, label)):
            continue
        key = (recovered(recoveries[label], pid), -score(errors, label))
        if key[0] > best_key[0] or (best != "default" and key > best_key):
            best, best_key = label, key
    return best


def report(args) -> str:
    """The study's Markdown: each task's median error and each load's recovery per variant,
    the PID's recoveries, the scores, the verdict and the long-horizon checks."""
    labels, variants = list(VARIANTS), list(VARIANTS.values())
    errors, recoveries, oscillator, delayed = by_variant(
        args.jobs, labels, variants, _measure, _recoveries, _oscillator, _delayed)
    pid = pid_recoveries()
    judged = with_checks(errors, oscillator, delayed)
    rows = task_rows(errors) + verdict_rows(errors, judged)
    rec = ["| load: median recovery (s) | relay PID | " + " | ".join(labels) + " |",
           "|---" * (len(labels) + 2) + "|"]
    for t in pid:
        rec.append(f"| {t} | {pid[t]:.3g} | " + " | ".join(
            f"{np.median(recoveries[v][t]):.3g}" for v in labels) + " |")
    rec.append("| within twice the PID's | | " + " | ".join(
        str(recovered(recoveries[v], pid)) for v in labels) + " |")
    return ("The action after a surprise, TUNING seeds and draws only.\n"
            "Made by `python -m studies.control_tasks.surprise_action`.  Medians over seeds "
            "1000-1002 (the random regimes: draws 1000-1059, with the share below 0.01; the "
            "paper's figures 0.0006 / 0.0046 / 0.0017).  The rule: the module docstring.\n\n"
            + "\n".join(rows) + "\n\n" + "\n".join(rec) + "\n\n"
            + "\n".join(long_horizon_rows(oscillator, delayed))
            + f"\n\nBy the rule: {choose(judged, recoveries, pid, errors)}.\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
