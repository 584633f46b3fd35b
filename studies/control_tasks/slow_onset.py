"""The slow-onset rule (Algorithm 3 where a plant shows little of its early response in the
first tick), measured on TUNING draws and tasks only: which plants the onset ratio
(:func:`ideomotor_ctrl.protocols.onset_ratio`) moves, and which ``delay`` serves them.

Part 1: the onset ratio of the paper's random networks over tuning draws 1000-1999 and of the
textbook plants without a dead time, against the threshold; the draws it moves, with the error
of Algorithm 2 and of the rule's Algorithm 3 (``delay`` 5) on the paper's sine (mean absolute
error over the last 100 of 3000 ticks).  Part 2: the moved tuning tasks
of :mod:`studies.control_tasks.scan` (and the aircraft pitch on steps of seed 1) with
Algorithm 3 at several ``delay``, median over seeds 1000-1002 of the mean absolute error over
the last half, beside the relay-tuned PID.  Run from the repository's root::

    python -m studies.control_tasks.slow_onset --out studies/control_tasks/slow_onset.md

Examples
--------
>>> DELAYS
(5, 10, 15)
"""

from __future__ import annotations

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn.sizing import DEAD_TIME_MARGIN, SLOW_ONSET
from ideomotor_ctrl.protocols import onset_ratio
from studies.command import run_study
from studies.control_tasks.scan import TASKS, error

REGIMES = ("rnn-converging", "rnn-oscillatory", "rnn-diverging")
TUNING_DRAWS = tuple(range(1000, 2000))
TEXTBOOK = ("linear-oscillator", "first-order-lag", "second-order", "integrator-lag",
            "non-minimum-phase", "tank", "aircraft-pitch", "double-pendulum-cart")
DELAYS = (5, 10, 15)
SEEDS = (1000, 1001, 1002)
MOVED_TASKS = {
    "second-order-steps": TASKS["second-order-steps"],
    "integrator-steps": TASKS["integrator-steps"],
    "aircraft-pitch-steps": ("aircraft-pitch", ic.targets.random_steps(
        duration=200, amplitude=0.2, seed=1), 2000),
}


def ratios() -> tuple[list[str], list[str]]:
    """Part 1's rows: the ratios, and the moved draws with both forms' errors."""
    rows = ["| plant | draws | onset ratio: min | 1 % | median | moved (below "
            f"{SLOW_ONSET}) |", "|---|---|---|---|---|---|"]
    moved = ["| regime | draw | onset ratio | Algorithm 2 | Algorithm 3, delay 5 |",
             "|---|---|---|---|---|"]
    for name in REGIMES:
        r = np.array([onset_ratio(ic.plants.make(name, seed=s)) for s in TUNING_DRAWS])
        lo, p1, med = np.nanpercentile(r, [0, 1, 50])
        rows.append(f"| {name} | {r.size} | {lo:.3g} | {p1:.3g} | {med:.3g} | "
                    f"{int((r < SLOW_ONSET).sum())} |")
        for i in np.flatnonzero(r < SLOW_ONSET):
            errors = [_sine_error(name, TUNING_DRAWS[i], d) for d in (0, DEAD_TIME_MARGIN)]
            moved.append(f"| {name} | {TUNING_DRAWS[i]} | {r[i]:.3g} | {errors[0]:.3g} | "
                         f"{errors[1]:.3g} |")
    for name in TEXTBOOK:
        r = onset_ratio(ic.plants.make(name))
        rows.append(f"| {name} | 1 | {r:.3g} | | | {int(r < SLOW_ONSET)} |")
    return rows, moved


def _sine_error(regime: str, draw: int, delay: int) -> float:
    """Mean absolute error over the last 100 of 3000 ticks on the sine of period 100, the
    controller seeded ``draw + 7`` (``inf`` if the run did not finish)."""
    plant = ic.plants.make(regime, seed=draw)
    ctrl = ic.IDRNN.for_plant(plant, seed=draw + 7, delay=delay)
    run = ic.simulate(plant, ctrl, ic.targets.sine(period=100), 3000)
    return run.mae(last=100) if run.finished else float("inf")


def delays() -> list[str]:
    """Part 2's rows."""
    head = ["Algorithm 2"] + [f"delay {d}" for d in DELAYS] + ["pid-relay"]
    rows = ["| task | " + " | ".join(head) + " |", "|---" * (len(head) + 1) + "|"]
    for task, (plant, ref, steps) in MOVED_TASKS.items():
        cells = []
        for params in [{"delay": 0}] + [{"delay": d} for d in DELAYS]:
            cells.append(np.median([error(plant, ref, steps, "idrnn", s, params=params)
                                    for s in SEEDS]))
        cells.append(error(plant, ref, steps, "pid-relay", SEEDS[0]))
        rows.append(f"| {task} | " + " | ".join(f"{c:.3g}" for c in cells) + " |")
    return rows


def report(args) -> str:
    """The study's Markdown."""
    rows, moved = ratios()
    return "\n".join(
        ["The slow-onset rule on TUNING draws and tasks only.",
         "Made by `python -m studies.control_tasks.slow_onset`.", "",
         "Onset ratio (first tick's change over the largest of the first 10 ticks, "
         "quickest level of the action range):", ""] + rows
        + ["", "The draws it moves:", ""] + moved
        + ["", "Algorithm 3's delay on the moved tuning tasks (median over seeds "
           "1000-1002, mean absolute error over the last half):", ""] + delays()) + "\n"


def main(argv=None) -> None:
    run_study(__doc__, report, argv)


if __name__ == "__main__":
    main()
