"""Settings for the two-input two-output plants, chosen on TUNING references and seeds only:
seeds 1000+ and a set-point reference the test scenario ``comparisons/extensions-mimo.toml``
does not use (other step ticks, sizes and signs).

For each plant, each IDRNN variant (the registry's ``idrnn``, ``IDRNN.for_plant``, with one or
two existing parameters changed) and NEPSAC with the plant as its model at several prediction
horizons ``N2``; the figure is the mean absolute error over both outputs and the ticks after
the first step (IAE per tick), its median over the seeds.  Run from the repository's root::

    python -m studies.extensions.mimo_tuning --seeds 2 --out studies/extensions/mimo_tuning.md

Examples
--------
>>> sorted(PLANTS)
['quadruple-tank-min-phase', 'quadruple-tank-nonmin-phase', 'rnn-coupled']
"""

from __future__ import annotations

import warnings

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.seeding import seed_streams
from studies.command import run_study

#: Tuning references, as offsets from the plant's resting output: (ticks, offsets) of
#: set-point steps, and the run's length.  The test scenario steps y1 at 1000 and y2 at 2500.
TUNING_STEPS = ([0, 700, 1800], [[0.0, 0.0], [-0.3, 0.0], [-0.3, 0.4]])
TICKS = 3000
PLANTS = ("quadruple-tank-min-phase", "quadruple-tank-nonmin-phase", "rnn-coupled")
#: IDRNN variants: existing parameters only.
VARIANTS = {
    "default": {},
    "motor_damping=0.1": {"motor_damping": 0.1},
    "delay=10": {"delay": 10},
    "delay=30": {"delay": 30},
}
HORIZONS = (31, 100, 200)  # NEPSAC's N2 (31: its default d + 30 on these plants)
SEEDS = tuple(range(1000, 1010))


def reference(plant) -> np.ndarray:
    """The tuning reference on ``plant``: :data:`TUNING_STEPS` from its resting output."""
    rest = plant.output(plant.x0)
    times, offsets = TUNING_STEPS
    return ic.targets.set_points(times, [rest + np.array(o) for o in offsets])(
        np.arange(TICKS + 100))


def error_after_first_step(run) -> float:
    """Mean ``|r - y|`` over both outputs from the first step on (``inf`` if it failed)."""
    if not run.finished:
        return float("inf")
    start = TUNING_STEPS[0][1]
    return float(np.abs(run.r[start:] - run.y[start:]).mean())


def measure(plant_name: str, make, seeds) -> float:
    """Median over ``seeds`` of :func:`error_after_first_step` for the controllers ``make(plant,
    stream)`` (the plant and controller streams of each seed, as the runner draws them)."""
    out = []
    for seed in seeds:
        plant_ss, ctrl_ss = seed_streams(seed)
        plant = ic.plants.make(plant_name, seed=plant_ss)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            run = ic.simulate(plant, make(plant, ctrl_ss), reference(plant), steps=TICKS)
        out.append(error_after_first_step(run))
    return float(np.median(out))


def table(seeds) -> list[str]:
    """The study's Markdown table: one row per controller setting, one column per plant."""
    rows = [f"| setting | {' | '.join(PLANTS)} |", "|---|" + "---|" * len(PLANTS)]
    settings = {f"idrnn {k}": (lambda p, s, v=v: ic.controllers.make("idrnn", seed=s, plant=p,
                                                                       **v), seeds)
                for k, v in VARIANTS.items()}
    settings |= {f"nepsac N2={n}": (lambda p, s, n=n: ic.NEPSAC(model=p, N2=n), seeds[:1])
                 for n in HORIZONS}
    for label, (make, used) in settings.items():
        cells = [f"{measure(name, make, used):.4g}" for name in PLANTS]
        rows.append(f"| {label} | {' | '.join(cells)} |")
    return rows


def report(args) -> str:
    """The study's Markdown for the command line's ``args``."""
    seeds = SEEDS[: args.seeds]
    return "\n".join([
        "# MIMO settings on tuning references and seeds",
        "",
        f"Made by `python -m studies.extensions.mimo_tuning --seeds {args.seeds}` "
        f"(seeds {seeds[0]}-{seeds[-1]}; NEPSAC is deterministic and runs the first).  Median "
        f"of the mean |r - y| over both outputs from tick {TUNING_STEPS[0][1]} to {TICKS}.",
        "",
        *table(seeds), ""])


def main(argv=None) -> None:
    """Print (or write to ``--out``) the table over the first ``--seeds`` tuning seeds."""
    run_study(__doc__, report, argv, lambda ap: ap.add_argument("--seeds", type=int, default=2))


if __name__ == "__main__":
    main()
