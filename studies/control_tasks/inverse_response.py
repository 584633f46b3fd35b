"""A rule measured and rejected: Algorithm 3 where a plant's step response starts the wrong
way (the non-minimum-phase plant's inverse response), on TUNING draws and tasks only.

The test: at every level of the action range (:func:`ideomotor_ctrl.protocols.step_differences`,
200 ticks), the first tick's change has the opposite sign of the settled change (the mean of
the last 20 ticks, within 1 % of its range and at least 0.9 of the largest change); the rule's
``delay`` is the latest tick at which the response takes the settled sign, plus 5.  Part 1: the
non-minimum-phase tuning task of :mod:`studies.control_tasks.scan` at several ``delay``; part
2: the random-network tuning draws 1000-1999 the test moves, Algorithm 2 against the rule on the
paper's sine.  Run from the repository's root::

    python -m studies.control_tasks.inverse_response --out studies/control_tasks/inverse_response.md

Examples
--------
>>> inverse_response(ic.plants.make("non-minimum-phase"))
(True, 13)
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn.sizing import DEAD_TIME_MARGIN
from ideomotor_ctrl.protocols import step_differences
from studies.control_tasks.scan import TASKS, error
from studies.control_tasks.slow_onset import REGIMES, TUNING_DRAWS, _sine_error

DELAYS = (0, 5, 10, 13, 18, 25)
SEEDS = (1000, 1001, 1002)


def inverse_response(plant, window: int = 200) -> tuple[bool, int]:
    """Whether ``plant`` (one action, one output) starts the wrong way at every level, and the
    latest tick at which its response takes the settled sign (0 where it does not)."""
    flips, crossing = [], 0
    for moves in step_differences(plant, window=window):
        d = moves[0][:, 0]
        final = d[-20:].mean()
        settled = abs(final) >= 0.9 * np.abs(d).max() and np.ptp(d[-20:]) <= 0.01 * abs(final)
        flips.append(bool(settled and np.sign(d[1]) == -np.sign(final)))
        if flips[-1]:
            crossing = max(crossing, 1 + int(np.argmax(np.sign(d[1:]) == np.sign(final))))
    wrong_way = bool(flips) and all(flips)
    return wrong_way, crossing if wrong_way else 0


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
    """Part 2's rows: the random-network tuning draws the test moves."""
    rows = ["| regime | draw | rule's delay | Algorithm 2 | rule |", "|---|---|---|---|---|"]
    for name in REGIMES:
        for draw in TUNING_DRAWS:
            moved, crossing = inverse_response(ic.plants.make(name, seed=draw))
            if moved:
                delay = crossing + DEAD_TIME_MARGIN
                rows.append(f"| {name} | {draw} | {delay} | {_sine_error(name, draw, 0):.3g} | "
                            f"{_sine_error(name, draw, delay):.3g} |")
    return rows


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", help="write the tables here (Markdown)")
    args = parser.parse_args(argv)
    with ic.single_blas_thread(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lag = inverse_response(ic.plants.make("non-minimum-phase"))[1]
        text = "\n".join(
            ["The inverse-response rule on TUNING draws and tasks only: rejected.",
             "Made by `python -m studies.control_tasks.inverse_response`.", "",
             f"The non-minimum-phase plant starts the wrong way; its response takes the settled "
             f"sign at tick {lag}.  Its tuning task (median over seeds 1000-1002, mean absolute "
             "error over the last half):", ""] + nmp_rows()
            + ["", "The random-network tuning draws the test moves (sine of period 100, mean "
               "absolute error over the last 100 of 3000 ticks):", ""] + draw_rows()) + "\n"
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
