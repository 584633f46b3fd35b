"""The inverse-response rule (Algorithm 3 where a plant's step response starts the wrong way,
the non-minimum-phase plant's undershoot), on TUNING draws and tasks only.

Part 1: the non-minimum-phase tuning task of :mod:`studies.control_tasks.scan` at several
``delay``.  Part 2: the random-network tuning draws 1000-1999 whose response starts the wrong
way at every level of the action range (:func:`starts_wrong_way`, the undershoot's size beside
it), Algorithm 2 against Algorithm 3 with ``delay`` = the tick the response turns + 5 on the
paper's sine; the rule (:func:`ideomotor_ctrl.protocols.inverse_response`) moves only those of
an undershoot above :data:`~ideomotor_ctrl.protocols.UNDERSHOOT`.  Run from the repository's
root::

    python -m studies.control_tasks.inverse_response --out studies/control_tasks/inverse_response.md

Examples
--------
>>> starts_wrong_way(ic.plants.make("non-minimum-phase"))[1]
13
"""

from __future__ import annotations

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn.sizing import DEAD_TIME_MARGIN
from ideomotor_ctrl.protocols import UNDERSHOOT, inverse_response, step_differences
from studies.command import run_study
from studies.control_tasks.scan import TASKS, error
from studies.control_tasks.slow_onset import REGIMES, TUNING_DRAWS, _sine_error

DELAYS = (0, 5, 10, 13, 18, 25)
SEEDS = (1000, 1001, 1002)


def starts_wrong_way(plant, window: int = 200) -> tuple[bool, int, float]:
    """Whether ``plant`` (one action, one output) starts the wrong way at every level (a settled
    response whose first move has the other sign), the latest tick at which it turns and the
    least undershoot (the wrong-way excursion over the settled change)."""
    flips, turn, under = [], 0, np.inf
    for moves in step_differences(plant, window=window):
        d = moves[0][:, 0]
        final = d[-20:].mean()
        settled = abs(final) >= 0.9 * np.abs(d).max() and np.ptp(d[-20:]) <= 0.01 * abs(final)
        signed = d * np.sign(final)
        moved = np.flatnonzero(signed)
        flips.append(bool(settled and moved.size and signed[moved[0]] < 0))
        if flips[-1]:
            t = int(np.argmax(signed > 0))
            turn, under = max(turn, t), min(under, -signed[:t].min() / abs(final))
    wrong_way = bool(flips) and all(flips)
    return wrong_way, turn if wrong_way else 0, under if wrong_way else 0.0


def nmp_rows() -> list[str]:
    """Part 1's rows: the non-minimum-phase tuning task at each delay."""
    plant, ref, steps = TASKS["nmp-steps"]
    head = [f"delay {d}" if d else "Algorithm 2" for d in DELAYS] + ["pid-relay"]
    cells = [np.median([error(plant, ref, steps, "idrnn", s, params={"delay": d})
                        for s in SEEDS]) for d in DELAYS]
    cells.append(error(plant, ref, steps, "pid-relay", SEEDS[0]))
    return ["| task | " + " | ".join(head) + " |", "|---" * (len(head) + 1) + "|",
            "| nmp-steps | " + " | ".join(f"{c:.3g}" for c in cells) + " |"]


def draw_rows() -> list[str]:
    """Part 2's rows: the random-network tuning draws that start the wrong way."""
    rows = ["| regime | draw | undershoot | moved by the rule | delay | Algorithm 2 | "
            "Algorithm 3 |", "|---|---|---|---|---|---|---|"]
    for name in REGIMES:
        for draw in TUNING_DRAWS:
            plant = ic.plants.make(name, seed=draw)
            wrong, turn, under = starts_wrong_way(plant)
            if wrong:
                delay = turn + DEAD_TIME_MARGIN
                moved = "yes" if inverse_response(plant) else "no"
                rows.append(f"| {name} | {draw} | {under:.3g} | {moved} | {delay} | "
                            f"{_sine_error(name, draw, 0):.3g} | "
                            f"{_sine_error(name, draw, delay):.3g} |")
    return rows


def report(args) -> str:
    """The study's Markdown."""
    _, turn, under = starts_wrong_way(ic.plants.make("non-minimum-phase"))
    return "\n".join(
        ["The inverse-response rule on TUNING draws and tasks only.",
         "Made by `python -m studies.control_tasks.inverse_response`.", "",
         f"The non-minimum-phase plant starts the wrong way by {under:.3g} of its settled "
         f"change and turns at tick {turn}.  Its tuning task (median over seeds 1000-1002, "
         "mean absolute error over the last half):", ""] + nmp_rows()
        + ["", "The random-network tuning draws that start the wrong way (sine of period "
           "100, mean absolute error over the last 100 of 3000 ticks); the rule moves those "
           f"of an undershoot above {UNDERSHOOT}:", ""] + draw_rows()) + "\n"


def main(argv=None) -> None:
    run_study(__doc__, report, argv)


if __name__ == "__main__":
    main()
