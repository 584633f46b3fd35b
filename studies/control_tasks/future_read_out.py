"""What Algorithm 3's line 8 sees of the error at its horizon, on TUNING seeds only: a
diagnosis, which chooses nothing.

Line 8 of Algorithm 3 moves the action by what the future read-out predicts is missing at the
horizon, ``r - yhat[k + delay]``.  Where the read-out predicts the set point whatever the plant
does, line 8 sees no error to remove and the output creeps back on the plant's own time
constant.  This study measures, on the ticks of a hold (the reference shown unchanged for at
least twice the horizon, after learning; and apart, only the ticks of a hold older than
:data:`SETTLED`), the *seen share*: the least-squares coefficient of
the error line 8 sees, ``r - yhat``, on the error that came, ``r - y[k + delay]`` (1: line 8
sees the whole error; 0: none of it).  The tasks are Algorithm 3's among the tuning tasks of
:mod:`studies.control_tasks.scan` and :mod:`studies.control_tasks.goal_read_out` (the registry's
IDRNN, as ``for_plant`` sets it up), and the heating tank of ``comparisons/heating-tank.toml``
at 10 000 ticks (in ``comparisons/heating-tank/report.md`` the default's index at 5000
ticks is within 2 % of its index at 50 000).

Run from the repository's root::

    python -m studies.control_tasks.future_read_out \\
        --out studies/control_tasks/future_read_out.md --jobs 2

Examples
--------
>>> import numpy as np
>>> r, y = np.zeros(40), np.r_[np.zeros(20), -np.ones(20)]
>>> seen_share(r, y, r.copy(), horizon=5, start=0)["share"]  # the read-out predicts r
0.0
"""

from __future__ import annotations

import copy
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.compare import load
from ideomotor_ctrl.compare.runner import run_task
from ideomotor_ctrl.seeding import seed_streams
from studies.command import run_study
from studies.control_tasks.goal_read_out import load_reference
from studies.control_tasks.mu_perception import arguments
from studies.control_tasks.scan import TASKS

#: Ticks of a hold after which a set-point step's transient is over on these tasks: the
#: second row of each task counts those ticks only.
SETTLED = 100
#: Tuning seeds.
SEEDS = (1000, 1001, 1002)
#: The tasks, each ``(name, first tick counted)``: Algorithm 3's tuning tasks at a long and a
#: short horizon (``second-order``: ``delay`` 5) and the heating tank; a load task's own window
#: (the load at tick 2500, ``goal_read_out``'s) is read beside its whole run.
TASKS_READ = (("non-minimum-phase-load", 1000), ("nmp-steps", 1000), ("fopdt-steps", 1000),
              ("second-order-load", 1000), ("heating-tank", 5000))
LOAD_WINDOW = (2500, 2800)
HEATING_TANK_TICKS = 10_000
ROOT = Path(__file__).resolve().parents[2]


def seen_share(shown: np.ndarray, y: np.ndarray, future: np.ndarray, *, horizon: int,
               start: int, stop: int | None = None,
               held_for: int | None = None) -> dict[str, float]:
    """The seen share over the held ticks ``k`` in ``[start, stop)``: ``shown[k]`` the reference
    line 8 aimed ``y[k + horizon]`` at, ``future[k]`` its prediction of that output; a tick is
    held once ``shown`` has not changed for ``held_for`` ticks (default ``2 horizon``).
    Returns the share, the mean
    ``|shown - y[k + horizon]|`` (``error``), the mean ``|shown - future|`` (``seen``) and the
    number of ticks.

    Examples
    --------
    >>> r, y = np.zeros(40), np.r_[np.zeros(20), -np.ones(20)]
    >>> seen_share(r, y, y - 0.0, horizon=0, start=0)["share"]  # a perfect prediction
    1.0
    """
    n = len(shown) - horizon
    stop = n if stop is None else min(stop, n)
    changed = np.r_[True, shown[1:n] != shown[: n - 1]]
    last_change = np.maximum.accumulate(np.where(changed, np.arange(n), 0))
    ticks = np.arange(n)
    held_for = 2 * horizon if held_for is None else held_for
    held = (ticks - last_change >= held_for) & (ticks >= start) & (ticks < stop)
    came = (shown[:n] - y[horizon:horizon + n])[held]
    seen = (shown[:n] - future[:n])[held]
    denominator = float(came @ came)
    return {"share": float(seen @ came / denominator) if denominator else float("nan"),
            "error": float(np.abs(came).mean()) if came.size else float("nan"),
            "seen": float(np.abs(seen).mean()) if seen.size else float("nan"),
            "ticks": int(held.sum())}


def textbook_run(task: str, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """``(shown, y, future, delay)`` of the registry's IDRNN on a tuning task (simulate shows
    ``r[k + preview]`` at tick ``k``)."""
    ss = seed_streams(seed)
    if task.endswith("-load"):
        name = task.removesuffix("-load")
        plant = ic.plants.make(name, seed=ss[0], load=1.0, load_time=250.0)
        reference, ticks = load_reference(name), 3000
    else:
        name, reference, ticks = TASKS[task]
        plant = ic.plants.make(name, seed=ss[0])
    ctrl = ic.controllers.make("idrnn", seed=ss[1], plant=plant)
    run = ic.simulate(plant, ctrl, reference, ticks, record=("future",))
    r = run.r[:, 0]
    shown = np.r_[r[ctrl.preview:], np.full(ctrl.preview, r[-1])]
    return shown, run.y[:, 0], run.signals["future"][:, 0], ctrl.delay


def heating_tank_task(seed: int, steps: int, params: dict | None = None, **fields) -> dict:
    """The heating-tank comparison's ``idrnn-default`` task on ``seed`` for ``steps`` ticks,
    ``params`` added to its controller's and ``fields`` to the task's (``record``, ``key``)."""
    scenario = load(ROOT / "comparisons" / "heating-tank.toml")
    task = next(t for t in scenario.tasks() if t["key"].split("--")[1] == "idrnn-default")
    task = copy.deepcopy(task) | {"seed": seed, "steps": steps} | fields
    task["controller"]["params"] = dict(task["controller"]["params"]) | (params or {})
    return task


def heating_tank_run(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """``(shown, y, future, delay)`` of the heating-tank comparison's ``idrnn-default`` row on
    ``seed`` for :data:`HEATING_TANK_TICKS` (that comparison shows ``z[k]`` at tick ``k``)."""
    task = heating_tank_task(seed, HEATING_TANK_TICKS, record=["future"],
                             key=f"future-read-out-{seed}")
    out = run_task(task)
    delay = int(task["controller"]["resolved"]["delay"])
    a = out["arrays"]
    return a["r"][:, 0], a["y"][:, 0], a["signal.future"][:, 0], delay


def measure(job: tuple[str, int, int]) -> list[dict]:
    """The rows of one task and seed: the whole run, and a load's own window."""
    task, start, seed = job
    shown, y, future, delay = (heating_tank_run(seed) if task == "heating-tank"
                               else textbook_run(task, seed))
    rows = [{"task": task, "seed": seed, "delay": delay, "part": f"from tick {start}"}
            | seen_share(shown, y, future, horizon=delay, start=start),
            {"task": task, "seed": seed, "delay": delay,
             "part": f"from tick {start}, held {SETTLED} ticks"}
            | seen_share(shown, y, future, horizon=delay, start=start, held_for=SETTLED)]
    if task.endswith("-load"):
        lo, hi = LOAD_WINDOW
        rows.append({"task": task, "seed": seed, "delay": delay,
                     "part": f"after the load ({lo}-{hi})"}
                    | seen_share(shown, y, future, horizon=delay, start=lo, stop=hi))
    return rows


def table(rows: list[dict]) -> str:
    """The Markdown table: per task and part, the medians over the seeds."""
    lines = ["| task | delay | ticks counted | seen share | mean \\|r - y[k + delay]\\| "
             "| mean \\|r - yhat\\| |", "|---|---|---|---|---|---|"]
    parts = dict.fromkeys((row["task"], row["part"]) for row in rows)
    for task, part in parts:
        group = [row for row in rows if (row["task"], row["part"]) == (task, part)]
        med = {k: float(np.median([row[k] for row in group])) for k in ("share", "error", "seen")}
        lines.append(f"| {task} | {group[0]['delay']} | {part} | {med['share']:.2f} | "
                     f"{med['error']:.3g} | {med['seen']:.3g} |")
    return "\n".join(lines) + "\n"


def make_text(args) -> str:
    """The study's page."""
    jobs = [(task, start, seed) for task, start in TASKS_READ for seed in SEEDS]
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = [row for part in pool.map(measure, jobs) for row in part]
    return ("# What Algorithm 3's line 8 sees of the error at its horizon\n\n"
            "Made by `python -m studies.control_tasks.future_read_out --out "
            "studies/control_tasks/future_read_out.md --jobs 2` (tuning seeds "
            f"{SEEDS[0]}-{SEEDS[-1]}, medians over them; held ticks only). It chooses "
            "nothing.\n\n" + table(rows))


def main(argv=None) -> str:
    """The command line (module docstring)."""
    return run_study(__doc__, make_text, argv, add_arguments=arguments)


if __name__ == "__main__":
    main()
