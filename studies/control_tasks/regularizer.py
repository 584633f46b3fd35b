"""The non-fading regulariser ``mu`` of Algorithm 1 (line 1, ``P <- P - mu P^2``) against RLS
estimator windup, on TUNING draws and tasks only: on a calm loop the forgetting factor lets the
inverse correlation matrix ``P`` grow in every direction the reservoir does not excite (the
trace of ``P_a`` sits at its bound ``p_a_trace_max = 1e10`` even on the paper's sine tasks),
and the first change of activity (a set-point edge, a load) meets a huge gain.  Line 1 bounds
``P``'s eigenvalues near ``(1 - lambda) / mu`` and leaves the excited directions as they are.

Each variant is the registry's ``idrnn`` with ``mu_a`` (and ``mu_p``) changed; figures are
medians over seeds of the mean absolute error over the last half of each control task (the
tasks of :mod:`studies.control_tasks.scan` and a load on the first-order lag, seeds 1000-1002),
and over random-network tuning draws 1000-1019 of the last 100 of 3000 ticks on the paper's sine
(with the share below 0.01).  The decision rule, fixed before any of its results was seen: adopt
the variant of the lowest geometric mean, over the eight control tasks, of its median error
over the default's, provided that on each random regime its median is at most 1.5 times the
default's and its share below 0.01 at most 0.05 lower; else keep the default
(:func:`verdict`).  Run from the repository's root::

    python -m studies.control_tasks.regularizer --out studies/control_tasks/regularizer.md

Examples
--------
>>> VARIANTS["default"]
{}
"""

from __future__ import annotations

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.seeding import seed_streams
from studies.command import run_study
from studies.control_tasks.scan import TASKS, error

VARIANTS = {
    "default": {},
    "mu_a 1e-6": {"mu_a": 1e-6},
    "mu_a, mu_p 1e-6": {"mu_a": 1e-6, "mu_p": 1e-6},
    "mu_a 1e-4": {"mu_a": 1e-4},
    "mu_a 1e-2": {"mu_a": 1e-2},
    "mu_a, mu_p 1e-4": {"mu_a": 1e-4, "mu_p": 1e-4},
    "mu_a 1e-2, mu_p 1e-4": {"mu_a": 1e-2, "mu_p": 1e-4},
}
SEEDS = (1000, 1001, 1002)
DRAWS = tuple(range(1000, 1020))
REGIMES = ("rnn-converging", "rnn-oscillatory", "rnn-diverging")
LOAD = ("first-order-lag", {"load": 1.0, "load_time": 250.0},
        ic.targets.square_wave(period=2000, amplitude=0.5), 3000)


def load_error(params: dict, seed: int) -> float:
    """Mean absolute error over the last 500 ticks (the 50 s after the load)."""
    name, plant_params, ref, steps = LOAD
    ss = seed_streams(seed)
    plant = ic.plants.make(name, seed=ss[0], **plant_params)
    ctrl = ic.controllers.make("idrnn", seed=ss[1], plant=plant, **params)
    run = ic.simulate(plant, ctrl, ref, steps)
    return run.mae(last=500) if run.finished else float("inf")


def sine_errors(regime: str, params: dict) -> np.ndarray:
    """The last-100-tick error of each tuning draw on the paper's sine."""
    out = []
    for draw in DRAWS:
        ss = seed_streams(draw)
        plant = ic.plants.make(regime, seed=ss[0])
        ctrl = ic.controllers.make("idrnn", seed=ss[1], plant=plant, **params)
        run = ic.simulate(plant, ctrl, ic.targets.sine(period=100), 3000)
        out.append(run.mae(last=100) if run.finished else np.inf)
    return np.array(out)


def measure(params: dict) -> tuple[list[float], list[tuple[float, float]]]:
    """A variant's median error on each control task, and its median and share below 0.01 on
    each random regime."""
    tasks = [float(np.median([error(p, ref, n, "idrnn", s, params=params) for s in SEEDS]))
             for p, ref, n in TASKS.values()]
    tasks.append(float(np.median([load_error(params, s) for s in SEEDS])))
    regimes = []
    for regime in REGIMES:
        e = sine_errors(regime, params)
        regimes.append((float(np.median(e)), float(np.mean(e < 0.01))))
    return tasks, regimes


def verdict(results: dict) -> str:
    """The module's decision rule on ``{label: measure(...)}`` (``"default"`` among them).

    Examples
    --------
    >>> verdict({"default": ([1.0], [(1.0, 1.0)]), "x": ([0.5], [(1.2, 0.96)])})
    'x'
    >>> verdict({"default": ([1.0], [(1.0, 1.0)]), "x": ([0.5], [(2.0, 1.0)])})
    'default'
    """
    base_tasks, base_regimes = results["default"]
    best, best_score = "default", 1.0
    for label, (tasks, regimes) in results.items():
        score = float(np.exp(np.mean(np.log(np.divide(tasks, base_tasks)))))
        keeps = all(m <= 1.5 * bm and s >= bs - 0.05
                    for (m, s), (bm, bs) in zip(regimes, base_regimes, strict=True))
        if keeps and score < best_score:
            best, best_score = label, score
    return best


def table() -> str:
    """The study's table and verdict (Markdown)."""
    head = list(TASKS) + ["lag-load"] + [f"{r} (< 0.01)" for r in REGIMES]
    rows = ["| variant | " + " | ".join(head) + " | tasks against the default |",
            "|---" * (len(head) + 2) + "|"]
    results = {}
    for label, params in VARIANTS.items():
        results[label] = tasks, regimes = measure(params)
        ratio = np.exp(np.mean(np.log(np.divide(tasks, results["default"][0]))))
        cells = [f"{t:.3g}" for t in tasks] + [f"{m:.3g} ({s:.2f})" for m, s in regimes]
        rows.append(f"| {label} | " + " | ".join(cells) + f" | {ratio:.2f} |")
        print(rows[-1], flush=True)
    chosen = verdict(results)
    return "\n".join(rows) + "\n\nBy the rule: " + (
        "keep the default." if chosen == "default" else f"adopt {chosen}.")


def report(args) -> str:
    """The study's Markdown."""
    return ("The regulariser mu against RLS estimator windup, TUNING seeds and draws only.\n"
            "Made by `python -m studies.control_tasks.regularizer`.  Last column: the "
            "geometric mean over the eight control tasks of the error over the default's. "
            "The rule (module docstring): the lowest of these whose random-network medians "
            "stay within 1.5 times the default's and shares below 0.01 within 0.05.\n\n"
            + table() + "\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv)


if __name__ == "__main__":
    main()
