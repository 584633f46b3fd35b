"""A reference trajectory for line 8 (``trajectory_pole``), on TUNING seeds and tasks only.

Line 8 aims the output ``h`` ticks ahead (1 for Algorithm 2, ``delay`` for Algorithm 3) at the
reference itself: where the reference steps, the learned inverse asks for the whole change at
once.  Predictive controllers aim along a reference trajectory from the output instead (EPSAC,
De Keyser 2003): ``r - a^h (r - y[k])`` with a pole ``a`` per tick
(:func:`ideomotor_ctrl.controllers.idrnn.steps.reference_trajectory`).  The non-minimum-phase
plant is where the default does worst on set-point steps (the test table
``comparisons/tasks-setpoint``: 2.8 times the relay-tuned PID's error), and a plant whose
response starts the wrong way is the textbook case for a slower closed loop.

Each of the six textbook plants runs three task kinds of the test families with other seeds:
set-point steps every 30 s (reference seeds 11 and 12; the test table's is 7), the sine of
``tasks-tracking`` and the input load of ``tasks-disturbance`` (not on the fopdt plant, whose
load is a test task only: the tuning loads are those of
:data:`studies.control_tasks.goal_read_out.LOADS`); plant and controller seeds 1000-1004.
Beside them the relay-tuned PID on the same tasks.

A prototype run on the non-minimum-phase plant's tasks came first (scratch, the poles 0.8 to
0.95): the poles 0.9 and above halve its set-point error, cost its sine, and from 0.926 on
its load.  The rule, the package's rule for a default
(:mod:`studies.control_tasks.mu_perception`), fixed before this study's run: a pole becomes
``for_plant``'s default for a plant that shows an inverse response only if its geometric mean
over the non-minimum-phase plant's four tuning tasks of its median error over the default's is
at most 0.95; the lowest such.  The other plants show what the pole does as a user's option.
The first run chose 0.9 (score 0.862: the steps 0.208 / 0.364 to 0.0858 / 0.134, the sine
0.0125 to 0.0445, the load 0.0948 to 0.097).  This page is its run again under the same rule
after the default learned Algorithm 3's future read-out open loop beyond the short horizon
(``future_moves``, ``studies/control_tasks/future_moves.md``), which changed what line 8 sees
at a step; the test part's ablation (``studies/control_tasks/ablation.md``) had read the pole
as near neutral there on the non-minimum-phase steps and load, and six times worse on its sine.
Run from the repository's root::

    python -m studies.control_tasks.reference_trajectory \
        --out studies/control_tasks/reference_trajectory.md

Examples
--------
>>> sorted(POLES), TASK_KINDS
([0.0, 0.85, 0.9, 0.95], ('steps-11', 'steps-12', 'sine', 'load'))
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.seeding import seed_streams
from studies.command import run_study
from studies.control_tasks.goal_read_out import LOADS, load_reference
from studies.control_tasks.mu_perception import MARGIN, arguments

PLANTS = ("first-order-lag", "second-order", "integrator-lag", "fopdt", "non-minimum-phase",
          "tank")
POLES = (0.0, 0.85, 0.9, 0.95)
TASK_KINDS = ("steps-11", "steps-12", "sine", "load")
SEEDS = tuple(range(1000, 1005))
#: The plant whose tuning tasks decide (the one of the suite with an inverse response).
DECIDING = "non-minimum-phase"


def kinds(plant_name: str) -> tuple[str, ...]:
    """The task kinds run on ``plant_name``: a load only where it is a tuning task."""
    return TASK_KINDS if plant_name in LOADS else TASK_KINDS[:-1]


def task(plant_name: str, kind: str):
    """``(reference, ticks, last, plant_params)`` of a task kind on ``plant_name``: the test
    families' shapes (the tank's about 0.5 m), errors over the last ``last`` ticks."""
    level = {"amplitude": 0.2, "offset": 0.5} if plant_name == "tank" else {"amplitude": 1.0}
    if kind.startswith("steps-"):
        ref = ic.targets.random_steps(duration=300, min_change=0.25, seed=int(kind[6:]),
                                      **level)
        return ref, 2000, 1000, {}
    if kind == "sine":
        return ic.targets.sine(period=300, **level), 2000, 1000, {}
    return load_reference(plant_name), 3000, 500, {"load": 1.0, "load_time": 250.0}


def run_error(plant_name: str, kind: str, seed: int, controller: str = "idrnn",
              params: dict | None = None) -> float:
    """The mean absolute error (``inf`` if the run did not finish) of the registry's
    ``controller`` with ``params`` on a task kind, for ``seed``'s plant and controller."""
    ref, ticks, last, plant_params = task(plant_name, kind)
    ss = seed_streams(seed)
    plant = ic.plants.make(plant_name, seed=ss[0], **plant_params)
    ctrl = ic.controllers.make(controller, seed=ss[1], plant=plant, **(params or {}))
    run = ic.simulate(plant, ctrl, ref, ticks)
    return run.mae(last=last) if run.finished else float("inf")


def error(args: tuple) -> float:
    """:func:`run_error` of ``(plant name, task kind, seed, controller name, pole)``."""
    plant_name, kind, seed, controller, pole = args
    params = {"trajectory_pole": pole} if controller == "idrnn" else {}
    return run_error(plant_name, kind, seed, controller, params)


def measure(jobs: int) -> dict[tuple, float]:
    """Each (plant, kind, variant)'s median over :data:`SEEDS`; variants are the poles and
    ``"pid-relay"``."""
    cases = [(p, k, s, "idrnn", a) for p in PLANTS for k in kinds(p) for s in SEEDS
             for a in POLES]
    cases += [(p, k, s, "pid-relay", 0.0) for p in PLANTS for k in kinds(p) for s in SEEDS]
    with ProcessPoolExecutor(jobs) as pool:
        errors = list(pool.map(error, cases, chunksize=4))
    out: dict[tuple, list[float]] = {}
    for (p, k, _, c, a), e in zip(cases, errors, strict=True):
        out.setdefault((p, k, a if c == "idrnn" else c), []).append(e)
    return {key: float(np.median(v)) for key, v in out.items()}


def score(medians: dict[tuple, float], plant_name: str, pole: float) -> float:
    """The geometric mean over the plant's :func:`kinds` of ``pole``'s median over the
    default's."""
    return float(np.exp(np.mean([np.log(medians[plant_name, k, pole]
                                        / medians[plant_name, k, 0.0])
                                 for k in kinds(plant_name)])))


def choose(medians: dict[tuple, float]) -> float:
    """The module's rule: the pole of the lowest score on :data:`DECIDING`, if at most
    :data:`~studies.control_tasks.mu_perception.MARGIN`, else 0 (none).

    Examples
    --------
    >>> m = {(DECIDING, k, a): 1.0 for k in TASK_KINDS for a in POLES}
    >>> choose(m), choose(m | {(DECIDING, k, 0.9): 0.5 for k in TASK_KINDS})
    (0.0, 0.9)
    """
    best, best_score = 0.0, MARGIN
    for pole in POLES[1:]:
        s = score(medians, DECIDING, pole)
        if s <= best_score:
            best, best_score = pole, s
    return best


def rows(medians: dict[tuple, float]) -> list[str]:
    """The table: per plant and task kind, the median of each pole and of the PID, then each
    plant's scores."""
    head = " | ".join(f"pole {a:g}" for a in POLES)
    out = [f"| plant | task | {head} | pid-relay |",
           "|---|---|" + "---|" * (len(POLES) + 1)]
    for p in PLANTS:
        for k in kinds(p):
            cells = " | ".join(f"{medians[p, k, a]:.3g}" for a in POLES)
            out.append(f"| {p} | {k} | {cells} | {medians[p, k, 'pid-relay']:.3g} |")
    out += ["", "Score (geometric mean over the plant's tasks of the median over pole 0's):", "",
            "| plant | " + " | ".join(f"pole {a:g}" for a in POLES[1:]) + " |",
            "|---|" + "---|" * (len(POLES) - 1)]
    for p in PLANTS:
        out.append(f"| {p} | " + " | ".join(f"{score(medians, p, a):.3g}" for a in POLES[1:])
                   + " |")
    return out


def report(args) -> str:
    """The study's Markdown: the medians, the scores and the verdict."""
    medians = measure(args.jobs)
    chosen = choose(medians)
    verdict = (f"pole {chosen:g} for plants with an inverse response" if chosen
               else "none (the default stays at pole 0)")
    return ("A reference trajectory for line 8 (`trajectory_pole`), TUNING seeds and tasks "
            "only.\nMade by `python -m studies.control_tasks.reference_trajectory`.  Medians "
            "over seeds 1000-1004 of the mean absolute error (set points and sine: the last "
            "1000 of 2000 ticks; load: the last 500 of 3000, the load at tick 2500).  The "
            f"rule: the module docstring (on {DECIDING}, a score of at most {MARGIN}).\n\n"
            + "\n".join(rows(medians)) + f"\n\nBy the rule: {verdict}.\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()
