"""Which existing IDRNN parameters close the gap on ordinary control tasks, measured on TUNING
tasks and seeds only (seeds 1000+, references the test scenarios ``comparisons/tasks-*.toml``
do not use).

Each variant is the registry's ``idrnn`` (``IDRNN.for_plant``) with one or two parameters
changed; each task is a textbook plant and a reference; the figure is the mean absolute error
over the last half of the run, its median over the seeds, with the relay-tuned PID and the MRAC
(where it applies) beside.  Run from the repository's root::

    python -m studies.control_tasks.scan --seeds 2 --out studies/control_tasks/scan.md

Examples
--------
>>> sorted(TASKS)[:3]
['fopdt-steps', 'integrator-steps', 'lag-reference-model']
"""

from __future__ import annotations

import warnings

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.seeding import seed_streams
from studies.command import run_study

#: Tuning tasks: (plant, reference, ticks).  The test scenarios use other reference seeds and
#: periods (random steps seed 7, reference-model period 400, sine period 300).
TASKS = {
    "lag-reference-model": ("first-order-lag", ic.targets.reference_model(
        period=300, amplitude=1.0, time_constant=10.0), 3000),
    "lag-steps": ("first-order-lag", ic.targets.random_steps(
        duration=250, amplitude=1.0, seed=1), 2000),
    "second-order-steps": ("second-order", ic.targets.random_steps(
        duration=250, amplitude=1.0, seed=1), 2000),
    "fopdt-steps": ("fopdt", ic.targets.random_steps(duration=250, amplitude=1.0, seed=1), 2000),
    "integrator-steps": ("integrator-lag", ic.targets.random_steps(
        duration=250, amplitude=1.0, seed=1), 2000),
    "nmp-steps": ("non-minimum-phase", ic.targets.random_steps(
        duration=250, amplitude=1.0, seed=1), 2000),
    "tank-steps": ("tank", ic.targets.random_steps(
        duration=250, amplitude=0.2, offset=0.5, seed=1), 2000),
}
#: IDRNN variants: existing parameters only (the code is not changed by this study).
VARIANTS = {
    "default": {},
    "delay=2": {"delay": 2},
    "delay=5": {"delay": 5},
    "delay=10": {"delay": 10},
    "delay=20": {"delay": 20},
    "u_start=1": {"u_start": 1.0},
    "du_max=0.05": {"du_max": 0.05},
    "lambda_a=0.99": {"lambda_a": 0.99},
    "tau=0.1": {"tau": 0.1},
    "warmup=1500": {"warmup": 1500},
    "fully connected": {"motor_from_perception": True},
}
#: Mechanisms the IDRNN does not have, tried around it without changing its code
#: (:class:`Shaped`): a first-order prefilter of the reference of time constant ``prefilter``
#: ticks (the motor target shaped at a step) and an outer integral of the error of gain
#: ``integral`` per tick added to the reference it is shown (integral action).
MECHANISMS = {
    "prefilter 10 ticks": {"prefilter": 10.0},
    "integral 0.01": {"integral": 0.01},
    "prefilter + integral": {"prefilter": 10.0, "integral": 0.01},
}
SEEDS = tuple(range(1000, 1010))


class Shaped:
    """A controller shown a shaped reference: ``r_f`` (a first-order filter of ``r`` with time
    constant ``prefilter`` ticks, 0: none) plus ``z``, the sum of ``integral (r - y)`` (0:
    none), in the normalised signals ``simulate`` gives; everything else is ``inner``'s.

    Examples
    --------
    >>> import numpy as np
    >>> c = Shaped(ic.PID(kp=1.0), prefilter=0.0, integral=0.5)
    >>> [float(c.step(np.zeros(1), np.ones(1))[0]) for _ in range(2)]
    [1.0, 1.5]
    """

    def __init__(self, inner, *, prefilter: float = 0.0, integral: float = 0.0):
        self.inner = inner
        self.a = float(np.exp(-1.0 / prefilter)) if prefilter > 0 else 0.0
        self.ki = float(integral)
        self.reset_shaping()

    def reset_shaping(self) -> None:
        """Filter and integral back to none."""
        self.rf = None
        self.z = 0.0

    def reset(self) -> None:
        """The inner controller's reset and the shaping's."""
        self.inner.reset()
        self.reset_shaping()

    def step(self, y, r):
        """One tick of ``inner`` shown ``r_f + z``."""
        r = np.asarray(r, dtype=float)
        self.rf = r.copy() if self.rf is None else self.a * self.rf + (1 - self.a) * r
        shown = self.rf + self.z
        self.z = self.z + self.ki * (r - np.asarray(y, dtype=float)[: r.size])
        return self.inner.step(y, shown)

    def __getattr__(self, name):
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)


def error(plant_name: str, reference, steps: int, controller: str, seed: int,
          shaping: dict | None = None, params: dict | None = None) -> float:
    """Mean absolute error over the last half of one run (``inf`` if it did not finish);
    ``params``: the controller's keywords."""
    ss = seed_streams(seed)
    plant = ic.plants.make(plant_name, seed=ss[0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ctrl = ic.controllers.make(controller, seed=ss[1], plant=plant, **(params or {}))
    if shaping:
        ctrl = Shaped(ctrl, **shaping)
    run = ic.simulate(plant, ctrl, reference, steps)
    return run.mae(last=steps // 2) if run.finished else float("inf")


def scan(seeds: int) -> str:
    """The table of the scan (Markdown): median error of each variant on each task."""
    use = SEEDS[:seeds]
    head = "| variant | " + " | ".join(TASKS) + " |"
    rows = [head, "|" + "---|" * (len(TASKS) + 1)]
    idrnn_rows = ([(f"idrnn {label}", {"params": params}) for label, params in VARIANTS.items()]
                  + [(f"idrnn + {label}", {"shaping": shaping})
                     for label, shaping in MECHANISMS.items()])
    for label, how in idrnn_rows:
        cells = [_median_cell(plant, ref, steps, use, how) for plant, ref, steps in TASKS.values()]
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    for peer in ("pid-relay", "mrac", "mfac"):
        cells = []
        for plant, ref, steps in TASKS.values():
            if peer == "mrac" and plant != "first-order-lag":
                cells.append("-")
                continue
            params = ({"reference": "model-output"} if peer == "mrac"
                      and isinstance(ref, ic.targets.Target) and "model" in ref.name else {})
            cells.append(f"{error(plant, ref, steps, peer, use[0], params=params):.3g}")
        rows.append(f"| {peer} | " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def _median_cell(plant, ref, steps, seeds, how) -> str:
    """The median error of an IDRNN variant over ``seeds``, ``-`` where the variant refuses the
    plant (the fully connected one has no dead-time form)."""
    try:
        return f"{np.median([error(plant, ref, steps, 'idrnn', s, **how) for s in seeds]):.3g}"
    except ValueError:
        return "-"


def report(args) -> str:
    """The study's Markdown for the command line's ``args``."""
    table = scan(args.seeds)
    return (f"Median over tuning seeds {SEEDS[0]}-{SEEDS[args.seeds - 1]} of the mean absolute "
            "error over the last half of each run (PID, MRAC, MFAC: deterministic, one run).\n"
            f"Made by `python -m studies.control_tasks.scan --seeds {args.seeds}`.\n\n" + table)


def main(argv=None) -> None:
    """Command line: ``--seeds N`` (first N tuning seeds), ``--out FILE`` (the table)."""
    run_study(__doc__, report, argv, lambda ap: ap.add_argument("--seeds", type=int, default=2))


if __name__ == "__main__":
    main()
