"""Behind a dead time the plant declares: Algorithm 2 through it (the dead-time form) or
Algorithm 3 beyond it, by the plant's normalised dead time ``L / (L + T)``
(:func:`ideomotor_ctrl.protocols.apparent_lag`), on TUNING seeds and draws only.

The dead-time form rolls the reservoir through the actions on their way, as a Smith predictor
rolls its model: built for a dead time that dominates (rnn-delayed: ``L`` 50 ticks, ``T``
about 10).  For a lag-dominated plant (``T > L``: the fopdt plant, ``L`` 1 s, ``T`` 5 s) the
question is whether Algorithm 3 with ``delay = L + 5`` (the margin of
``sizing.DEAD_TIME_MARGIN``) does better.  Rows: the fopdt plant with its dead time of 1 s and,
for the other side of the rule, 8 s (``T < L``); for each, the dead-time form against
Algorithm 3 at ``delay = L + 5`` on the tasks of :mod:`studies.control_tasks.scan` (random
set-point steps, a 1 V input load on a square wave, a sine of period 30 s), medians over seeds
1000-1002 of the mean absolute error over the last half (the load: the 500 ticks after it).
Last, how many of rnn-delayed's tuning draws 1000-1999 the rule would move off the dead-time
form.  Run from the repository's root::

    python -m studies.control_tasks.lag_dominated --out studies/control_tasks/lag_dominated.md

Examples
--------
>>> [name for name, _ in PLANTS]
['fopdt (L 1 s)', 'fopdt (L 8 s)']
"""

from __future__ import annotations

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.protocols import apparent_lag, declared_dead_time
from ideomotor_ctrl.seeding import seed_streams
from studies.command import run_study

PLANTS = [("fopdt (L 1 s)", {"dead_time": 1.0}), ("fopdt (L 8 s)", {"dead_time": 8.0})]
SEEDS = (1000, 1001, 1002)
DRAWS = range(1000, 2000)
#: (task, reference, ticks, plant keywords, ticks scored at the end)
TASKS = [
    ("steps", ic.targets.random_steps(duration=250, amplitude=1.0, seed=1), 2000, {}, 1000),
    ("load", ic.targets.square_wave(period=2000, amplitude=0.5), 3000,
     {"load": 1.0, "load_time": 250.0}, 500),
    ("sine", ic.targets.sine(period=300), 2000, {}, 1000),
]


def error(plant_params: dict, task: tuple, seed: int, form: dict) -> float:
    """One run's mean absolute error over its scored ticks (``inf`` if it did not finish)."""
    _, ref, steps, extra, last = task
    ss = seed_streams(seed)
    plant = ic.plants.make("fopdt", seed=ss[0], **plant_params, **extra)
    ctrl = ic.controllers.make("idrnn", seed=ss[1], plant=plant, **form)
    run = ic.simulate(plant, ctrl, ref, steps)
    return run.mae(last=last) if run.finished else float("inf")


def rows() -> list[str]:
    """One row per plant: its reading, the rule's choice and each form's medians."""
    out = []
    for label, params in PLANTS:
        plant = ic.plants.make("fopdt", **params)
        L = declared_dead_time(plant)
        T = apparent_lag(plant, dead_time=L)
        chosen = ic.IDRNN.resolve({}, plant=plant)
        rule = f"delay {chosen['delay']}" if chosen["delay"] else f"dead_time {L}"
        forms = {"dead-time form": {"dead_time": L}, f"delay {L + 5}": {"delay": L + 5}}
        cells = []
        for form in forms.values():
            cells.append(" / ".join(f"{np.median([error(params, t, s, form) for s in SEEDS]):.3g}"
                                    for t in TASKS))
        out.append(f"| {label} | {L} | {T} | {L / (L + T):.2f} | {rule} | " + " | ".join(cells)
                   + " |")
        print(out[-1], flush=True)
    return out


def moved_draws() -> tuple[int, int]:
    """How many of rnn-delayed's tuning draws read lag-dominated, of how many."""
    moved = 0
    for d in DRAWS:
        plant = ic.plants.make("rnn-delayed", seed=seed_streams(d)[0])
        L = declared_dead_time(plant)
        moved += apparent_lag(plant, dead_time=L) > L
    return moved, len(DRAWS)


def report(args) -> str:
    """The study's Markdown."""
    head = ("| plant | L (ticks) | T (ticks) | L / (L + T) | the rule | dead-time form: steps / "
            "load / sine | Algorithm 3, delay L + 5: steps / load / sine |\n|---|---|---|---|---|"
            "---|---|\n")
    moved, of = moved_draws()
    return ("Behind a declared dead time: the dead-time form or Algorithm 3, TUNING seeds and "
            "draws only.\nMade by `python -m studies.control_tasks.lag_dominated`.  Medians over "
            "seeds 1000-1002 of the mean absolute error (module docstring).\n\n" + head
            + "\n".join(rows()) + f"\n\nrnn-delayed tuning draws 1000-1999 read lag-dominated "
            f"(moved to Algorithm 3 by the rule): {moved} of {of}.\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv)


if __name__ == "__main__":
    main()
