"""Which of ``rnn-delayed``'s draws the dead-time form fails on, on TUNING draws only: a
diagnosis, which chooses nothing.

The dead-time form (Algorithm 2 run through the dead time of 50, ``dead_time=50``) ends below
0.05 on about three draws in four of the paper's delayed random network
(``studies/control_tasks/dead_time_form.md``), and none of its gains measured one at a time
moved that (``dead_time_screen.md``, ``dead_time_innovation.md``).  A scratch run of 9000 ticks
on draws 1000-1059 showed that the draws it fails on do not learn slowly: their error over 100
ticks stays between 0.2 and 6 from the first thousand ticks to the last, most of the time above
what no action at all would leave (the sine's mean ``|r|``, ``2 / pi``).

This study reads, for each draw, the spectral radius ``rho`` of the network's linearisation at
the origin, ``(1 - lbar taubar) I + taubar Wbar`` (``tanh'(0) = 1``), where the output must
swing around 0: with ``rho > 1`` a deviation there grows by ``rho^50`` over the dead time
before the first action that answers it arrives (``rho = 1.1``: 117 times), the known limit of
predictor-based control of an unstable plant with a long dead time.  It runs the dead-time form
as ``dead_time_form.toml``'s ``idrnn-default`` row runs it, on draws 1000-1059 for 6000 ticks,
and tabulates the error over the last 100 ticks by ``rho``.

Probed in scratch after this study (tuning draws, none kept): the perception's own error one
tick ahead, ``|y[k] - W_pr v_r|``, is 0.3-0.75 per tick over ticks 4000-6000 on the failing
draws 1016 and 1021 (the output's mean ``|y|`` 1.5-3), against 0.013-0.02 on draw 1000, which
tracks: where it fails, the model fails too, not the inverse alone.  None of ``alpha`` 0.3 and
0.7 (the measured output in the perception, 0 by default through the dead time),
``lambda_p`` 0.9999, a warm-up of 2000 ticks or ``n_r`` 200 brought any of five failing draws
(1010, 1016, 1020, 1021, 1030) below 0.05; ``alpha`` kept three tracking draws (1000-1002)
within 0.0015 of their errors.  Probed in scratch later (tuning draws 1137 and 1230, which
end at 0.06-0.1, none kept): a linear model of 5 past outputs and actions fit online by RLS
predicts the output one tick ahead to 0.005-0.012, where the form's perception reads 0.10-0.15,
but 49 ticks ahead to 0.78-1.2, little better than holding the output (1.2-1.3); its predictions
fed through the roll in place of the perception's took both draws to 0.56-0.60.  The
innovation ``y - W_pr v_r`` 51 ticks ahead is predicted by a linear filter of its own past no
better than by 0.  Run from the repository's root::

    python -m studies.control_tasks.dead_time_failures \\
        --out studies/control_tasks/dead_time_failures.md --jobs 2

Examples
--------
>>> plant = build_plant({"name": "rnn-delayed"}, seed_streams(1000)[0])
>>> round(origin_radius(plant), 3)
1.026
"""

from __future__ import annotations

import copy
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from ideomotor_ctrl.compare import load
from ideomotor_ctrl.compare.builders import build_plant
from ideomotor_ctrl.compare.runner import run_task
from ideomotor_ctrl.seeding import seed_streams
from studies.command import run_study
from studies.control_tasks.mu_perception import arguments

ROOT = Path(__file__).resolve().parents[2]
DRAWS = tuple(range(1000, 1060))
#: The bins of ``rho`` (their lower edges; the last is open above).
EDGES = (0.0, 1.0, 1.05, 1.1, 1.15)
THRESHOLD = 0.05


def origin_radius(plant) -> float:
    """The spectral radius of ``plant``'s network linearised at the origin (the delay's
    inner :class:`~ideomotor_ctrl.plants.random_rnn.RandomRNN`)."""
    net = plant.inner
    A = net.decay * np.eye(net.n) + net.tau * net.W
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def comparison_task(draw: int) -> dict:
    """``dead_time_form.toml``'s ``idrnn-default`` task on ``draw``."""
    scenario = load(ROOT / "studies" / "control_tasks" / "dead_time_form.toml")
    task = next(t for t in scenario.tasks() if t["key"].split("--")[1] == "idrnn-default")
    return copy.deepcopy(task) | {"seed": draw, "key": f"dead-time-failures-{draw}"}


def measure(draw: int) -> dict:
    """One draw: its ``rho``, one-step gain ``c'b`` and the error over the last 100 ticks
    (``inf`` where the run did not finish)."""
    task = comparison_task(draw)
    plant = build_plant(task["plant"], seed_streams(draw)[0])
    out = run_task(task)
    error = (float(out["meta"]["metrics"]["mae_last"]) if out["meta"]["status"] == "finished"
             else float("inf"))
    gain = float((plant.inner.C @ plant.inner.B)[0, 0])
    return {"draw": draw, "rho": origin_radius(plant), "gain": gain, "error": error}


def bin_label(i: int) -> str:
    """The label of bin ``i`` of :data:`EDGES`."""
    if i == 0:
        return f"below {EDGES[1]:g}"
    if i == len(EDGES) - 1:
        return f"{EDGES[-1]:g} and above"
    return f"{EDGES[i]:g}-{EDGES[i + 1]:g}"


def table(rows: list[dict]) -> str:
    """Per bin of ``rho``: the draws, those below the threshold, the median error."""
    idx = np.searchsorted(EDGES, [r["rho"] for r in rows], side="right") - 1
    out = ["| rho at the origin | growth over the dead time, rho^50 | draws | below 0.05 | "
           "median error |", "|---|---|---|---|---|"]
    for i in range(len(EDGES)):
        errors = [r["error"] for r, j in zip(rows, idx, strict=True) if j == i]
        if not errors:
            continue
        growth = (f"up to {EDGES[i + 1] ** 50:.3g}" if i < len(EDGES) - 1
                  else f"{EDGES[i] ** 50:.3g} and more")
        below = sum(e < THRESHOLD for e in errors)
        out.append(f"| {bin_label(i)} | {growth} | {len(errors)} | {below} | "
                   f"{np.median(errors):.3g} |")
    return "\n".join(out) + "\n"


def failures(rows: list[dict]) -> str:
    """The draws above the threshold, by ``rho``."""
    bad = sorted((r for r in rows if not r["error"] < THRESHOLD), key=lambda r: r["rho"])
    out = ["| draw | rho | c'b | error |", "|---|---|---|---|"]
    out += [f"| {r['draw']} | {r['rho']:.3f} | {r['gain']:+.3f} | {r['error']:.3g} |"
            for r in bad]
    return "\n".join(out) + "\n"


def make_text(args) -> str:
    """The study's page."""
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(measure, DRAWS))
    nothing = float(np.mean(np.abs(np.sin(2 * np.pi * np.arange(100) / 100))))
    above = sum(r["error"] > nothing for r in rows if not r["error"] < THRESHOLD)
    n_bad = sum(not r["error"] < THRESHOLD for r in rows)
    return ("# Which rnn-delayed draws the dead-time form fails on\n\n"
            "Made by `python -m studies.control_tasks.dead_time_failures --out "
            "studies/control_tasks/dead_time_failures.md --jobs 2`: the dead-time form "
            "(`dead_time_form.toml`'s `idrnn-default`) on tuning draws "
            f"{DRAWS[0]}-{DRAWS[-1]}, 6000 ticks, the mean absolute error over the last 100, "
            "by the spectral radius `rho` of the network linearised at the origin (the module "
            "docstring).  It chooses nothing.\n\n" + table(rows)
            + f"\nThe {n_bad} draws above {THRESHOLD:g} ({above} of them above "
            f"{nothing:.3f}, the error of no action at all):\n\n" + failures(rows))


def main(argv=None) -> str:
    """The command line (module docstring)."""
    return run_study(__doc__, make_text, argv, add_arguments=arguments)


if __name__ == "__main__":
    main()
